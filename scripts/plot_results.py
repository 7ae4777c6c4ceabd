#!/usr/bin/python3
"""Figures and a Markdown report for mgtcal output folders.

Usage: scripts/plot_results.py [--trials-csv FILE] RUN_DIR [RUN_DIR ...]

For each folder (written by `mgtcal run` or `mgtcal sweep`) writes RUN_DIR/figures/*.png and
RUN_DIR/report.md, which links them. A single run gets the paper's before/after tables as bars,
errors against the Cramer-Rao bound, efficiency, the distribution of rotation errors (from
trials.csv, or the FILE given for it, when there is one, else from the quantiles) and the whole calibration's errors; a
sweep gets each stage's main metrics against the sweep axis (median with a 5-95 % band), the
efficiency and the failure rate against it, and where it localises a dipole, the errors users see
(position and heading) against the first axis.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mgtcal_results import (ANGLES, COMMON_SD, OFFSETS, REFERENCES, RMSD, SCALES, Run,  # noqa: E402
                            fmt, localisation_data, xyz)

# The paper's published figures (Tables 1 to 3), for comparison marks on the bars.
PAPER_TABLE1 = {  # sensor -> (before test 1, before test 2, after test 1, after test 2), nT
    1: (59.00, 59.86, 0.65, 0.46), 2: (54.76, 54.39, 1.30, 0.54),
    3: (124.60, 124.55, 1.02, 0.40), 4: (174.69, 175.06, 1.43, 0.42)}
PAPER_TABLE2 = {  # sensor -> (before x, y, z), (after x, y, z), nT
    2: ((425.94, 394.19, 400.66), (24.34, 42.86, 28.36)),
    3: ((629.06, 401.46, 301.94), (17.30, 20.33, 19.79)),
    4: ((576.62, 409.39, 484.59), (17.16, 20.46, 23.00))}
PAPER_TABLE3 = ((3355.33, 3037.14, 2317.77), (394.54, 555.99, 164.93))  # before, after (E, N, U), nT

STAGES = [("intrinsic", "Stage 1: intrinsic"), ("inter_sensor", "Stage 2: inter-sensor"),
          ("ins", "Stage 3: INS alignment"), ("pipeline", "Whole calibration")]


def colors(names):
    cmap = plt.get_cmap("tab10")
    out = {}
    for i, n in enumerate(names):
        out[n] = "0.6" if n == "uncalibrated" else "0.15" if n == "truth" else cmap(i % 10)
    return out


def set_scale(ax, values, axis="y"):
    """Log when the positive values span more than a decade, else linear from zero."""
    finite = [v for v in values if v is not None and math.isfinite(v)]
    positive = [v for v in finite if v > 0]
    setter = ax.set_yscale if axis == "y" else ax.set_xscale
    if positive and len(positive) == len(finite) and max(positive) / min(positive) > 10:
        setter("log")
    elif finite and min(finite) >= 0 and axis == "y":
        ax.set_ylim(bottom=0)


def save(fig, run, name, figures):
    os.makedirs(os.path.join(run.folder, "figures"), exist_ok=True)
    fig.tight_layout()
    fig.savefig(os.path.join(run.folder, "figures", name), dpi=110)
    plt.close(fig)
    figures.append(name)


# ------------------------------------------------------------------------------------------
# Single runs


def bars(ax, groups, series, values, errors, palette):
    width = 0.8 / max(1, len(series))
    for j, s in enumerate(series):
        xs = [i + (j - (len(series) - 1) / 2) * width for i in range(len(groups))]
        ax.bar(xs, values[s], width, yerr=errors[s], color=palette[s], label=s, capsize=2, error_kw={"lw": 0.7})
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(groups, fontsize=8)
    set_scale(ax, [v for s in series for v in values[s]])


def paper_tables(run, figures):
    """The paper's three before/after tables as bars: mean over trials, 5-95 % whiskers."""
    fig, axes = plt.subplots(3, 1, figsize=(11, 11))
    specs = [
        ("intrinsic", "total_field_sd_nT", [(v, "total_field_sd_nT", f"S{v}") for v in (1, 2, 3, 4)],
         "Table 1: sd of |B| (nT)"),
        ("inter_sensor", "rmsd_x_nT", [(v, f"rmsd_{a}_nT", f"S1-S{v} {a}") for v in (2, 3, 4) for a in "xyz"],
         "Table 2: RMSD to sensor 1 (nT)"),
        ("ins", "common_sd_e_nT", [(0, f"common_sd_{a}_nT", a.upper()) for a in "enu"],
         "Table 3: sd per nav axis in the common frame (nT)"),
    ]
    for ax, (stage, probe, groups, title) in zip(axes, specs):
        names = run.data_names(stage, probe)
        if not names:
            ax.set_visible(False)
            continue
        data = names[0]
        series = [e for e in run.estimators(stage) if e != "truth"]
        palette = colors(run.estimators(stage))
        values, errors = {}, {}
        for s in series:
            values[s], lo, hi = [], [], []
            for sensor, metric, _ in groups:
                r = run.select(stage, s, metric, data, sensor)
                m = r[0]["mean"] if r else math.nan
                values[s].append(m)
                lo.append(max(0.0, m - r[0]["p05"]) if r else 0.0)
                hi.append(max(0.0, r[0]["p95"] - m) if r else 0.0)
            errors[s] = [lo, hi]
        bars(ax, [g[2] for g in groups], series, values, errors, palette)
        paper = []
        if stage == "intrinsic":
            paper = [(i, PAPER_TABLE1[v][k]) for i, (v, _, _) in enumerate(groups) for k in range(4)]
        elif stage == "inter_sensor":
            paper = [(i, PAPER_TABLE2[v][k]["xyz".index(m[5])]) for i, (v, m, _) in enumerate(groups) for k in (0, 1)]
        else:
            paper = [(i, PAPER_TABLE3[k][i]) for i in range(3) for k in (0, 1)]
        ax.scatter([p[0] for p in paper], [p[1] for p in paper], marker="_", s=400, color="k", zorder=5,
                   label="paper (before, after)")
        ax.set_title(f"{title} on '{data}'", fontsize=10)
        # Outside the axes: inside, the legend hides the paper's markers.
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    save(fig, run, "paper_tables.png", figures)


def stage_error_rows(run):
    """(stage, estimator, label, pooled) for the parameter errors of each real estimator."""
    out = []
    for stage, metrics, label in [("intrinsic", OFFSETS, "offset nT"), ("intrinsic", SCALES, "scale ppm"),
                                  ("intrinsic", ANGLES, "angles arcsec"),
                                  ("inter_sensor", ["rotation_error_arcsec"], "rotation arcsec"),
                                  ("ins", ["rotation_error_arcsec"], "rotation arcsec")]:
        for e in run.estimators(stage, references=False):
            p = run.pooled(stage, e, metrics, "parameters")
            if p:
                out.append((stage, e, label, p))
    return out


def errors_and_efficiency(run, figures):
    rows = stage_error_rows(run)
    panels = []
    for stage, _, label, _ in rows:
        if (stage, label) not in panels:
            panels.append((stage, label))
    if not panels:
        return
    fig, axes = plt.subplots(2, len(panels), figsize=(3.2 * len(panels), 6.5), squeeze=False)
    for j, (stage, label) in enumerate(panels):
        mine = [r for r in rows if r[0] == stage and r[2] == label]
        names = [r[1] for r in mine]
        rmse = [r[3]["rmse"] for r in mine]
        bound = [r[3]["bound"] for r in mine]
        eff = [r[3]["efficiency"] for r in mine]
        ax = axes[0][j]
        ax.bar(range(len(names)), rmse, color="tab:blue", label="RMSE")
        ax.scatter(range(len(names)), bound, marker="_", s=300, color="k", zorder=5, label="Cramer-Rao bound")
        set_scale(ax, rmse + bound)
        ax.set_title(f"{dict(STAGES)[stage]}\n{label}", fontsize=9)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=45, ha="right", fontsize=7)
        if j == 0:
            ax.legend(fontsize=7)
        ax = axes[1][j]
        ax.bar(range(len(names)), eff, color="tab:orange")
        ax.axhline(1.0, color="k", lw=0.8)
        set_scale(ax, eff + [1.0])
        ax.set_title("efficiency = RMSE / bound", fontsize=9)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=45, ha="right", fontsize=7)
    save(fig, run, "errors_vs_bound.png", figures)


def rotation_distributions(run, figures):
    stages = [("inter_sensor", "Stage 2 rotation error (arcsec), sensors 2-4"), ("ins", "Stage 3 rotation error (arcsec)")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    trials = run.trials_csv()
    values = {}
    if trials:
        with open(trials, newline="") as f:
            for r in csv.DictReader(f):
                if r["metric"] == "rotation_error_arcsec" and r["stage"] in ("inter_sensor", "ins"):
                    v = float(r["value"])
                    if math.isfinite(v) and v > 0:
                        values.setdefault((r["stage"], r["estimator"]), []).append(v)
    for ax, (stage, title) in zip(axes, stages):
        names = [e for e in run.estimators(stage) if e != "truth"]
        palette = colors(run.estimators(stage))
        if trials:
            shown = [values[(stage, e)] for e in names if (stage, e) in values]
            lo = min((min(v) for v in shown), default=1e-3)
            hi = max((max(v) for v in shown), default=1.0)
            edges = [lo * (hi / lo) ** (k / 60) for k in range(61)]
            for e in names:
                if (stage, e) in values:
                    ax.hist(values[(stage, e)], bins=edges, histtype="step", color=palette[e], label=e, lw=1.2)
            ax.set_xscale("log")
            ax.set_ylabel("trials")
        else:
            for i, e in enumerate(names):
                for r in run.select(stage, e, "rotation_error_arcsec", "parameters"):
                    ax.plot([r["p05"], r["p95"]], [i, i], color=palette[e], lw=2)
                    ax.plot([r["median"]], [i], "o", color=palette[e])
            ax.set_yticks(range(len(names)))
            ax.set_yticklabels(names, fontsize=8)
            ax.set_xscale("log")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7)
    save(fig, run, "rotation_errors.png", figures)


def pipeline_errors(run, figures):
    names = run.estimators("pipeline")
    if not names:
        return
    datas = run.data_names("pipeline", "tensor_error_rms_nT_per_m")
    metrics = [("total_field_error_rms_nT", "|B| error, RMS (nT)", None), ("vector_error_rms_nT", "vector error, RMS (nT)", None),
               ("tensor_error_rms_nT_per_m", "tensor error, RMS (nT/m)", 0)]
    fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 4.5))
    palette = colors(names)
    for ax, (metric, title, sensor) in zip(axes, metrics):
        values = {n: [] for n in names}
        for n in names:
            for d in datas:
                p = run.pooled("pipeline", n, [metric], d, sensor=sensor)
                values[n].append(p["rmse"] if p else math.nan)
        bars(ax, datas, names, values, {n: None for n in names}, palette)
        ax.set_title(title, fontsize=10)
        ax.tick_params(axis="x", labelrotation=20)
        ax.legend(fontsize=7)
    save(fig, run, "whole_calibration.png", figures)


# ------------------------------------------------------------------------------------------
# Sweeps


def sweep_x(run):
    """x positions and tick labels of the sweep points; numeric when every label is a number."""
    labels = [" / ".join(dict.fromkeys(run.labels[p])) for p in run.points]
    try:
        xs = [float(l) for l in labels]
        positive = all(x > 0 for x in xs)
        log = positive and max(xs) / min(xs) >= 20
        return xs, labels, log, True
    except ValueError:
        return list(range(len(labels))), labels, False, False


def sweep_panels(run):
    """(stage, metric, data, sensor, title) of the figures' panels, where the run has them."""
    panels = []
    first = lambda stage, metric: (run.data_names(stage, metric) or [None])[0]  # noqa: E731
    validation = [d for d in run.data_names("pipeline", "tensor_error_rms_nT_per_m") if d.startswith("validation")]
    panels.append(("intrinsic", "offset_error_x_nT", "parameters", 1, "S1 x offset error (nT)"))
    panels.append(("intrinsic", "scale_error_x_ppm", "parameters", 1, "S1 x scale error (ppm)"))
    if validation and validation[0] in run.data_names("intrinsic", "total_field_error_rms_nT"):
        panels.append(("intrinsic", "total_field_error_rms_nT", validation[0], 1, f"S1 |B| error on {validation[0]} (nT)"))
    panels.append(("inter_sensor", "rotation_error_arcsec", "parameters", 2, "S2 rotation error (arcsec)"))
    panels.append(("inter_sensor", "rmsd_x_nT", first("inter_sensor", "rmsd_x_nT"), 2, "S1-S2 RMSD x, calibration data (nT)"))
    panels.append(("ins", "rotation_error_arcsec", "parameters", 0, "INS rotation error (arcsec)"))
    panels.append(("ins", "common_sd_e_nT", first("ins", "common_sd_e_nT"), 0, "sd of east in the common frame (nT)"))
    for d in validation:
        panels.append(("pipeline", "tensor_error_rms_nT_per_m", d, 0, f"tensor error on {d} (nT/m)"))
        panels.append(("pipeline", "total_field_error_rms_nT", d, 1, f"S1 |B| error on {d} (nT)"))
    return [p for p in panels if p[2] is not None and run.select(p[0], None, p[1], p[2], p[3])]


def sweep_figures(run, figures):
    xs, labels, log_x, numeric = sweep_x(run)
    axis_name = run.axes[0] if len(run.axes) == 1 else f"{run.axes[0]} (and {len(run.axes) - 1} more)"
    panels = sweep_panels(run)
    cols = 3
    rows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.9 * rows), squeeze=False)
    for k, (stage, metric, data, sensor, title) in enumerate(panels):
        ax = axes[k // cols][k % cols]
        palette = colors(run.estimators(stage))
        # Parameter errors: the references would only squash the scale (the exact calibration's are
        # zero, the uncalibrated ones the injected errors); their paper metrics show before and floor.
        names = [e for e in run.estimators(stage) if not (e in REFERENCES and data == "parameters")]
        signed = "offset_error" in metric or "scale_error" in metric
        plotted = []
        for n in names:
            pts = [run.select(stage, n, metric, data, sensor, p) for p in run.points]
            med = [r[0]["median"] if r and r[0]["n"] > 0 else math.nan for r in pts]
            lo = [r[0]["p05"] if r and r[0]["n"] > 0 else math.nan for r in pts]
            hi = [r[0]["p95"] if r and r[0]["n"] > 0 else math.nan for r in pts]
            ax.plot(xs, med, "-o", ms=3, color=palette[n], label=n)
            ax.fill_between(xs, lo, hi, color=palette[n], alpha=0.15)
            plotted += med + lo + hi
        if not signed:
            set_scale(ax, plotted)
        if log_x:
            ax.set_xscale("log")
        ax.set_xticks(xs)
        ax.set_xticklabels(labels, fontsize=7, rotation=30 if not numeric else 0)
        ax.set_title(f"{dict(STAGES)[stage]}: {title}", fontsize=9)
        ax.set_xlabel(axis_name, fontsize=8)
        if k % cols == 0:
            ax.legend(fontsize=6)
    for k in range(len(panels), rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    save(fig, run, "sweep_metrics.png", figures)

    # Efficiency and failure rate against the axis, per stage.
    eff_panels = [("intrinsic", OFFSETS, "offsets"), ("inter_sensor", ["rotation_error_arcsec"], "rotation"),
                  ("ins", ["rotation_error_arcsec"], "rotation")]
    fig, axes = plt.subplots(2, 3, figsize=(15.5, 7.5), squeeze=False)
    for j, (stage, metrics, what) in enumerate(eff_panels):
        names = run.estimators(stage, references=False)
        palette = colors(run.estimators(stage))
        efficiencies = [1.0]
        for n in names:
            eff = [(run.pooled(stage, n, metrics, "parameters", p) or {}).get("efficiency", math.nan) for p in run.points]
            fail = [(run.pooled(stage, n, metrics, "parameters", p) or {}).get("failure_rate", math.nan) for p in run.points]
            axes[0][j].plot(xs, eff, "-o", ms=3, color=palette[n], label=n)
            efficiencies += eff
            axes[1][j].plot(xs, [100 * f for f in fail], "-o", ms=3, color=palette[n], label=n)
        axes[0][j].axhline(1.0, color="k", lw=0.8)
        set_scale(axes[0][j], efficiencies)
        axes[0][j].set_title(f"{dict(STAGES)[stage]}: efficiency ({what}) = RMSE / CRLB", fontsize=9)
        axes[1][j].set_title(f"{dict(STAGES)[stage]}: failed trials (%)", fontsize=9)
        for i in (0, 1):
            if log_x:
                axes[i][j].set_xscale("log")
            axes[i][j].set_xticks(xs)
            axes[i][j].set_xticklabels(labels, fontsize=7, rotation=30 if not numeric else 0)
            axes[i][j].set_xlabel(axis_name, fontsize=8)
            axes[i][j].legend(fontsize=6)
    save(fig, run, "sweep_efficiency_failures.png", figures)


def user_error_figures(run, figures):
    """What users see (target localisation, compass heading) against the first sweep axis: one
    panel column per value of the axes after the second, one line style per value of the second,
    one colour per pipeline (median over trials, the references included)."""
    data = localisation_data(run)
    if data is None:
        return
    first = lambda p: run.labels[p][0]  # noqa: E731
    second = lambda p: run.labels[p][1] if len(run.labels[p]) > 1 else ""  # noqa: E731
    rest = lambda p: " / ".join(run.labels[p][2:])  # noqa: E731
    xs_labels = list(dict.fromkeys(first(p) for p in run.points))
    styles = list(dict.fromkeys(second(p) for p in run.points))
    columns = list(dict.fromkeys(rest(p) for p in run.points))
    try:
        xs = [float(l) for l in xs_labels]
    except ValueError:
        xs = list(range(len(xs_labels)))
    pipelines = run.estimators("pipeline")
    palette = colors(pipelines)
    metrics = [("target_error_rms_m", 0, "dipole position error (m)"), ("heading_error_rms_deg", 1, "S1 heading error (deg)")]
    fig, axes = plt.subplots(len(metrics), len(columns), figsize=(6.0 * len(columns), 4.2 * len(metrics)), squeeze=False)
    line_styles = ["-o", "--s", ":^", "-.v"]
    for j, column in enumerate(columns):
        for i, (metric, sensor, title) in enumerate(metrics):
            ax = axes[i][j]
            plotted = []
            for n in pipelines:
                if n == "uncalibrated":
                    continue
                for k, style in enumerate(styles):
                    points = {first(p): p for p in run.points if second(p) == style and rest(p) == column}
                    med = []
                    for x in xs_labels:
                        rows = run.select("pipeline", n, metric, data, sensor, points.get(x))
                        med.append(rows[0]["median"] if x in points and rows and rows[0]["n"] > 0 else math.nan)
                    label = f"{n}, {run.axes[1]} {style}" if style else n
                    ax.plot(xs, med, line_styles[k % len(line_styles)], ms=3, color=palette[n], label=label)
                    plotted += med
            set_scale(ax, plotted)
            ax.set_xticks(xs)
            ax.set_xticklabels(xs_labels, fontsize=7)
            ax.set_xlabel(run.axes[0], fontsize=8)
            ax.set_title(f"{title}, median; {column}" if column else f"{title}, median", fontsize=9)
            if i == 0 and j == 0:
                ax.legend(fontsize=6)
    save(fig, run, "user_errors.png", figures)


# ------------------------------------------------------------------------------------------
# The report


def stage_table(run, point=None):
    lines = []
    specs = [
        ("intrinsic", [("offset nT", OFFSETS), ("scale ppm", SCALES), ("angles arcsec", ANGLES)]),
        ("inter_sensor", [("rotation arcsec", ["rotation_error_arcsec"])]),
        ("ins", [("rotation arcsec", ["rotation_error_arcsec"])]),
    ]
    for stage, columns in specs:
        names = run.estimators(stage)
        if not names:
            continue
        header = ["estimator", "failed"]
        for label, _ in columns:
            header += [f"{label} RMSE", "CRLB", "eff"]
        lines.append(f"**{dict(STAGES)[stage]}** (errors against the truth; RMSE pooled over sensors and axes)\n")
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "---|" * len(header))
        for n in names:
            cells = [n]
            first = run.pooled(stage, n, columns[0][1], "parameters", point)
            cells.append(fmt(100 * first["failure_rate"], 1) + " %" if first else "-")
            for _, metrics in columns:
                p = run.pooled(stage, n, metrics, "parameters", point)
                cells += [fmt(p["rmse"], 2), fmt(p["bound"], 2), fmt(p["efficiency"], 2)] if p else ["-"] * 3
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    names = run.estimators("pipeline")
    datas = [d for d in run.data_names("pipeline", "tensor_error_rms_nT_per_m")]
    if names:
        lines.append("**Whole calibration** (RMSE over trials: total-field error of sensor 1 in nT, tensor error "
                     "in nT/m)\n")
        header = ["pipeline", "failed"] + [f"{d}: field, tensor" for d in datas]
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "---|" * len(header))
        for n in names:
            cells = [n]
            p0 = run.pooled("pipeline", n, ["rotation_error_arcsec"], "parameters", point)
            cells.append(fmt(100 * p0["failure_rate"], 1) + " %" if p0 else "-")
            for d in datas:
                b = run.pooled("pipeline", n, ["total_field_error_rms_nT"], d, point, 1)
                g = run.pooled("pipeline", n, ["tensor_error_rms_nT_per_m"], d, point, 0)
                cells.append(f"{fmt(b['rmse'] if b else None, 2)}, {fmt(g['rmse'] if g else None, 2)}")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def failure_table(run):
    if not run.failures:
        return "No estimator failed in any trial.\n"
    lines = ["| point | stage | estimator | sensor | status | count | rate |", "|---|---|---|---|---|---|---|"]
    for f in run.failures:
        labels = ", ".join(run.labels.get(f["point"], ())) or "-"
        lines.append(f"| {f['point']} ({labels}) | {f['stage']} | {f['estimator']} | {f['sensor']} | {f['status']} | "
                     f"{f['count']} | {fmt(100 * float(f['rate']), 1)} % |")
    return "\n".join(lines) + "\n"


def report(run, figures):
    m = run.manifest
    r = m["run"]
    lines = [f"# {run.name}", "", run.description, "",
             f"- scenario: `{m['scenario']['file']}` (copy: `scenario.yaml`), seed {r['seed']}, {r['trials']} trials per point, "
             f"{r['points']} point(s)",
             f"- program: mgtcal {m['version']}, {m['threads']} thread(s), {fmt(m['point_wall_time_s_total'], 1)} s "
             f"({fmt(m['trials_per_s'], 1)} trials/s)",
             "- statistics: `summary.csv` (one row per point, estimator and metric), failures: `failures.csv`, "
             "estimator run times: `timing.csv`",
             "- each stage's estimators are scored with the true calibration of the earlier stages; the pipelines "
             "end to end. `uncalibrated` and `truth` are the references (no calibration of that stage, the exact one).",
             ""]
    if run.axes:
        lines.append(f"Sweep over {', '.join('`' + a + '`' for a in run.axes)} ({r['mode']}).\n")
        for p in run.points:
            lines.append(f"## Point {p}: {', '.join(run.labels[p])}\n")
            lines.append(stage_table(run, p))
    else:
        lines.append(stage_table(run))
    lines.append("## Failures\n")
    lines.append(failure_table(run))
    lines.append("## Figures\n")
    for f in figures:
        lines.append(f"![{f}](figures/{f})\n")
    with open(os.path.join(run.folder, "report.md"), "w") as f:
        f.write("\n".join(lines))


def main(args):
    trials_csv = None
    if args[:1] == ["--trials-csv"]:
        trials_csv, args = args[1], args[2:]
    for folder in args:
        run = Run(folder, trials_csv)
        figures = []
        if run.axes:
            sweep_figures(run, figures)
            user_error_figures(run, figures)
        else:
            paper_tables(run, figures)
            errors_and_efficiency(run, figures)
            rotation_distributions(run, figures)
            pipeline_errors(run, figures)
        report(run, figures)
        print(f"{folder}: report.md and {len(figures)} figure(s)")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
