#!/usr/bin/python3
"""The figures of `mgtcal report` (scripts/report.py), one function per figure.

A single run gets the paper's before/after tables as bars, errors against the Cramer-Rao bound and
the efficiency with their intervals, every estimator against the paper's method (paired ratios,
with trials' values), the distribution of rotation errors (from trials.csv when there is one, else
from the quantiles) and the whole calibration's errors. A sweep is drawn by its factors
(mgtcal_results.Layout): with one factor, each stage's main metrics, the efficiency and the
failure rate against it (RMSE with its interval as a band); with two, one panel per estimator and
one line per level of the second factor; with three or more, a row of panels per level of the
factors after the second (small multiples); and the paper's method against its best competitor
(paired ratio and interval) and, where the run localises a dipole, the errors users see.
"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mgtcal_results import ANGLES, JUDGED, OFFSETS, PAPER, REFERENCES, SCALES, TARGET_MEDIAN, localisation_data  # noqa: E402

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
STAGE_TITLES = dict(STAGES)
# Each stage's judged error as (stage, metrics, data, sensor, "what (unit)") for the panels.
JUDGED_PANELS = [(stage, metrics, data, sensor, f"{what} ({unit})") for stage, (metrics, data, sensor, unit, what) in JUDGED.items()]


class Drawing:
    """What every figure needs: the run, its intervals (mgtcal_stats.Intervals), its factors
    (mgtcal_results.Layout), the output folder, and the list of (file, caption) drawn so far."""

    def __init__(self, run, ci, layout, out):
        self.run, self.ci, self.layout, self.out = run, ci, layout, out
        self.figures = []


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


def save(fig, d, name, caption):
    os.makedirs(os.path.join(d.out, "figures"), exist_ok=True)
    fig.tight_layout()
    path = os.path.join(d.out, "figures", name)
    fig.savefig(path + ".tmp", dpi=110, format="png")
    os.replace(path + ".tmp", path)
    plt.close(fig)
    d.figures.append((name, caption))


def interval_band(ax, xs, cells, color, label, style="-o"):
    """RMSEs against x with their intervals as a band; returns the values drawn (for the scale)."""
    value = [c["rmse"] if c else math.nan for c in cells]
    lo = [c["lo"] if c else math.nan for c in cells]
    hi = [c["hi"] if c else math.nan for c in cells]
    ax.plot(xs, value, style, ms=3, color=color, label=label)
    ax.fill_between(xs, lo, hi, color=color, alpha=0.18, lw=0)
    return value + lo + hi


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


def paper_tables(d):
    """The paper's three before/after tables as bars: mean over trials, 5-95 % whiskers."""
    run = d.run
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
    save(fig, d, "paper_tables.png", "The paper's Tables 1 to 3: the simulated metric (mean over trials, whiskers the 5 to 95 % range of the trials), the paper's before and after figures as black marks")



def stage_error_rows(d):
    """(stage, estimator, label, interval) for the parameter errors of each real estimator."""
    out = []
    for stage, metrics, label in [("intrinsic", OFFSETS, "offset nT"), ("intrinsic", SCALES, "scale ppm"),
                                  ("intrinsic", ANGLES, "angles arcsec"),
                                  ("inter_sensor", ["rotation_error_arcsec"], "rotation arcsec"),
                                  ("ins", ["rotation_error_arcsec"], "rotation arcsec")]:
        for e in d.run.estimators(stage, references=False):
            c = d.ci.rmse(stage, e, metrics, "parameters")
            if c:
                out.append((stage, e, label, c))
    return out


def whiskers(cells, key="rmse"):
    """Matplotlib's yerr (below, above) of intervals around their values."""
    lo_key, hi_key = ("lo", "hi") if key == "rmse" else ("eff_lo", "eff_hi")
    below = [max(0.0, c[key] - c[lo_key]) if math.isfinite(c[lo_key]) else 0.0 for c in cells]
    above = [max(0.0, c[hi_key] - c[key]) if math.isfinite(c[hi_key]) else 0.0 for c in cells]
    return [below, above]


def errors_and_efficiency(d):
    rows = stage_error_rows(d)
    panels = list(dict.fromkeys((stage, label) for stage, _, label, _ in rows))
    if not panels:
        return
    fig, axes = plt.subplots(2, len(panels), figsize=(3.2 * len(panels), 6.5), squeeze=False)
    for j, (stage, label) in enumerate(panels):
        mine = [r for r in rows if r[0] == stage and r[2] == label]
        names = [r[1] for r in mine]
        cells = [r[3] for r in mine]
        rmse = [c["rmse"] for c in cells]
        bound = [c["bound"] for c in cells]
        eff = [c["eff"] for c in cells]
        ax = axes[0][j]
        ax.bar(range(len(names)), rmse, color="tab:blue", label="RMSE", yerr=whiskers(cells), capsize=3,
               error_kw={"lw": 0.8})
        ax.scatter(range(len(names)), bound, marker="_", s=300, color="k", zorder=5, label="Cramer-Rao bound")
        set_scale(ax, rmse + bound)
        ax.set_title(f"{STAGE_TITLES[stage]}\n{label}", fontsize=9)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=45, ha="right", fontsize=7)
        if j == 0:
            ax.legend(fontsize=7)
        ax = axes[1][j]
        ax.bar(range(len(names)), eff, color="tab:orange", yerr=whiskers(cells, "eff"), capsize=3, error_kw={"lw": 0.8})
        ax.axhline(1.0, color="k", lw=0.8)
        set_scale(ax, eff + [1.0])
        ax.set_title("efficiency = RMSE / bound", fontsize=9)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=45, ha="right", fontsize=7)
    save(fig, d, "errors_vs_bound.png", "Each stage's parameter errors (RMSE pooled over sensors and axes, whiskers its "
         "interval) against the Cramer-Rao bound, and the efficiency RMSE / bound with its interval")


def paired_forest(d):
    """Single run: every estimator of a stage against the paper's method, ratio and interval."""
    if not d.ci.bootstrap:
        return
    panels = [(stage, metrics, data, sensor, what) for stage, metrics, data, sensor, what in JUDGED_PANELS
              if PAPER[stage] in d.run.estimators(stage) and len(d.run.estimators(stage, references=False)) > 1]
    if not panels:
        return
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 3.4), squeeze=False)
    for ax, (stage, metrics, data, sensor, what) in zip(axes[0], panels):
        others = [e for e in d.run.estimators(stage, references=False) if e != PAPER[stage]]
        ratios = [d.ci.ratio(stage, e, PAPER[stage], metrics, data, None, sensor) for e in others]
        for i, r in enumerate(ratios):
            if r and math.isfinite(r[0]):
                ax.plot([r[1], r[2]], [i, i], color="tab:blue", lw=2)
                ax.plot([r[0]], [i], "o", color="tab:blue")
        ax.axvline(1.0, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.set_yticks(range(len(others)))
        ax.set_yticklabels(others, fontsize=8)
        ax.set_title(f"{STAGE_TITLES[stage]}: {what}\nRMSE against {PAPER[stage]}'s (< 1: better)", fontsize=9)
    save(fig, d, "paired_against_paper.png", "Paired comparisons: each estimator's RMSE divided by the paper's method's "
         "over the same trials, with its bootstrap interval (an interval across 1 does not tell them apart)")


def rotation_distributions(d):
    run = d.run
    stages = [("inter_sensor", "Stage 2 rotation error (arcsec), sensors 2-4"), ("ins", "Stage 3 rotation error (arcsec)")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    trials = run.has_trials()
    for ax, (stage, title) in zip(axes, stages):
        names = [e for e in run.estimators(stage) if e != "truth"]
        palette = colors(run.estimators(stage))
        if trials:
            values = {e: [math.sqrt(v) for v in run.trial_squares(stage, e, "rotation_error_arcsec", "parameters").values()]
                      for e in names}
            shown = [v for v in values.values() if v and max(v) > 0]
            lo = max(1e-3, min((min(x for x in v if x > 0) for v in shown), default=1e-3))
            hi = max((max(v) for v in shown), default=1.0)
            edges = [lo * (hi / lo) ** (k / 60) for k in range(61)]
            for e in names:
                if values[e]:
                    ax.hist(values[e], bins=edges, histtype="step", color=palette[e], label=e, lw=1.2)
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
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    what = "histograms over trials (RMS over the sensors of each trial)" if trials else "median and 5 to 95 % range of the trials"
    save(fig, d, "rotation_errors.png", f"Rotation errors of stages 2 and 3: {what}")


def pipeline_errors(d):
    run = d.run
    names = run.estimators("pipeline")
    if not names:
        return
    datas = run.data_names("pipeline", "tensor_error_rms_nT_per_m")
    metrics = [("total_field_error_rms_nT", "|B| error, RMS (nT)", None), ("vector_error_rms_nT", "vector error, RMS (nT)", None),
               ("tensor_error_rms_nT_per_m", "tensor error, RMS (nT/m)", 0)]
    fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 4.5))
    palette = colors(names)
    for ax, (metric, title, sensor) in zip(axes, metrics):
        values, errors = {}, {}
        for n in names:
            cells = [d.ci.rmse("pipeline", n, [metric], data, None, sensor) for data in datas]
            values[n] = [c["rmse"] if c else math.nan for c in cells]
            errors[n] = whiskers([c or {"rmse": math.nan, "lo": math.nan, "hi": math.nan} for c in cells])
        bars(ax, datas, names, values, errors, palette)
        ax.set_title(title, fontsize=10)
        ax.tick_params(axis="x", labelrotation=20)
        ax.legend(fontsize=7)
    save(fig, d, "whole_calibration.png", "The whole calibration's errors on each experiment (RMSE over trials, "
         "whiskers its interval)")


# ------------------------------------------------------------------------------------------
# Sweeps


def sweep_panels(run):
    """(stage, metric, data, sensor, title) of the one-factor figure's panels, where the run has them."""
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
    for v in validation:
        panels.append(("pipeline", "tensor_error_rms_nT_per_m", v, 0, f"tensor error on {v} (nT/m)"))
        panels.append(("pipeline", "total_field_error_rms_nT", v, 1, f"S1 |B| error on {v} (nT)"))
    return [p for p in panels if p[2] is not None and run.select(p[0], None, p[1], p[2], p[3])]


def x_axis(ax, d, xs, labels, log_x):
    if log_x:
        ax.set_xscale("log")
    ax.set_xticks(xs)
    numeric = xs != list(range(len(labels))) or all(l.replace(".", "", 1).isdigit() for l in labels)
    ax.set_xticklabels(labels, fontsize=7, rotation=0 if numeric else 30)
    ax.set_xlabel(d.layout.names[0], fontsize=8)


def shown_estimators(run, stage, data):
    # Parameter errors: the references would only squash the scale (the exact calibration's are
    # zero, the uncalibrated ones the injected errors); their paper metrics show before and floor.
    return [e for e in run.estimators(stage) if not (e in REFERENCES and data == "parameters")]


def one_factor_figures(d):
    run = d.run
    xs, labels, log_x = d.layout.x()
    panels = sweep_panels(run)
    cols = 3
    rows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.9 * rows), squeeze=False)
    for k, (stage, metric, data, sensor, title) in enumerate(panels):
        ax = axes[k // cols][k % cols]
        palette = colors(run.estimators(stage))
        plotted = []
        for n in shown_estimators(run, stage, data):
            cells = [d.ci.rmse(stage, n, [metric], data, p, sensor) for p in run.points]
            plotted += interval_band(ax, xs, cells, palette[n], n)
        set_scale(ax, plotted)
        x_axis(ax, d, xs, labels, log_x)
        ax.set_title(f"{STAGE_TITLES[stage]}: {title}", fontsize=9)
        if k % cols == 0:
            ax.legend(fontsize=6)
    for k in range(len(panels), rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    save(fig, d, "sweep_metrics.png", f"Each stage's main metrics against {d.layout.names[0]}: RMSE over trials, "
         "the band its interval")

    fig, axes = plt.subplots(2, len(JUDGED_PANELS), figsize=(15.5, 7.5), squeeze=False)
    for j, (stage, metrics, data, sensor, what) in enumerate(JUDGED_PANELS):
        palette = colors(run.estimators(stage))
        efficiencies, failed = [1.0], [0.0]
        for n in run.estimators(stage, references=False):
            cells = [d.ci.rmse(stage, n, metrics, data, p, sensor) for p in run.points]
            eff = [c["eff"] if c else math.nan for c in cells]
            axes[0][j].plot(xs, eff, "-o", ms=3, color=palette[n], label=n)
            axes[0][j].fill_between(xs, [c["eff_lo"] if c else math.nan for c in cells],
                                    [c["eff_hi"] if c else math.nan for c in cells], color=palette[n], alpha=0.18, lw=0)
            efficiencies += eff
            fail = [(run.pooled(stage, n, metrics, data, p) or {}).get("failure_rate", math.nan) for p in run.points]
            axes[1][j].plot(xs, [100 * f for f in fail], "-o", ms=3, color=palette[n], label=n)
            failed += [100 * f for f in fail if math.isfinite(f)]
        axes[1][j].set_ylim(0, max(5.0, 1.1 * max(failed)))  # percent; none failed: an empty 0-5 % scale
        axes[0][j].axhline(1.0, color="k", lw=0.8)
        set_scale(axes[0][j], efficiencies)
        axes[0][j].set_title(f"{STAGE_TITLES[stage]}: efficiency ({what.split(' (')[0]}) = RMSE / CRLB", fontsize=9)
        axes[1][j].set_title(f"{STAGE_TITLES[stage]}: failed trials (%)", fontsize=9)
        for i in (0, 1):
            x_axis(axes[i][j], d, xs, labels, log_x)
            axes[i][j].legend(fontsize=6)
    save(fig, d, "sweep_efficiency_failures.png", f"Efficiency (band: its interval) and failed trials against "
         f"{d.layout.names[0]}")


def faceted_figures(d):
    """Two factors or more: per stage, one panel per estimator (columns) and per level combination
    of factors 3 and up (rows), x the first factor, one line per level of the second."""
    run, layout = d.run, d.layout
    xs, labels, log_x = layout.x()
    seconds = layout.levels(1)
    shades = plt.get_cmap("viridis")
    multiples = layout.multiples()
    validation = [v for v in run.data_names("pipeline", "tensor_error_rms_nT_per_m") if v.startswith("validation")]
    specs = [(stage, metrics, data, sensor, what) for stage, metrics, data, sensor, what in JUDGED_PANELS]
    if validation:
        specs.append(("pipeline", ["tensor_error_rms_nT_per_m"], validation[-1], 0, f"tensor error on {validation[-1]} (nT/m)"))
    for stage, metrics, data, sensor, what in specs:
        names = shown_estimators(run, stage, data)
        if not names:
            continue
        fig, axes = plt.subplots(len(multiples), len(names), figsize=(3.6 * len(names), 3.1 * len(multiples)),
                                 squeeze=False, sharey=True)
        plotted = []
        for i, rest in enumerate(multiples):
            for j, n in enumerate(names):
                ax = axes[i][j]
                for k, second in enumerate(seconds):
                    points = [layout.point_at((first, second) + rest) for first in labels]
                    if all(p is None for p in points):
                        continue
                    cells = [d.ci.rmse(stage, n, metrics, data, p, sensor) if p is not None else None for p in points]
                    color = shades(k / max(1, len(seconds) - 1) * 0.85)
                    plotted += interval_band(ax, xs, cells, color, f"{layout.names[1]} = {second}")
                x_axis(ax, d, xs, labels, log_x)
                where = "; ".join(f"{layout.names[f + 2]} = {l}" for f, l in enumerate(rest))
                ax.set_title(f"{n}" + (f"\n{where}" if where else ""), fontsize=8)
                if j == 0 and ax.get_legend_handles_labels()[0]:
                    ax.legend(fontsize=6)
        set_scale(axes[0][0], plotted)
        fig.suptitle(f"{STAGE_TITLES[stage]}: {what}, RMSE over trials (band: its interval)", fontsize=10)
        save(fig, d, f"sweep_{stage}.png", f"{STAGE_TITLES[stage]}: {what} against {layout.names[0]}, one panel per "
             f"estimator, one line per {layout.names[1]}" + (", one row per level of the other factors" if multiples != [()] else ""))


def best_competitor(d, stage, metrics, data, sensor):
    """The estimator other than the paper's with the smallest RMSE summed in logs over the points."""
    score = {}
    for n in d.run.estimators(stage, references=False):
        if n == PAPER[stage]:
            continue
        cells = [d.ci.rmse(stage, n, metrics, data, p, sensor) for p in d.run.points]
        logs = [math.log(c["rmse"]) for c in cells if c and c["rmse"] > 0]
        if len(logs) == len(cells):
            score[n] = sum(logs)
    return min(score, key=score.get) if score else None


def paired_sweep(d):
    """The paper's method against its best competitor at every point: ratio and interval."""
    if not d.ci.bootstrap:
        return
    run, layout = d.run, d.layout
    xs, labels, log_x = layout.x()
    panels = []
    for stage, metrics, data, sensor, what in JUDGED_PANELS:
        if PAPER[stage] in run.estimators(stage):
            other = best_competitor(d, stage, metrics, data, sensor)
            if other:
                panels.append((stage, metrics, data, sensor, what, other))
    if not panels:
        return
    seconds = layout.levels(1) if len(layout.names) > 1 else [None]
    multiples = layout.multiples() if len(layout.names) > 1 else [()]
    shades = plt.get_cmap("viridis")
    fig, axes = plt.subplots(len(multiples), len(panels), figsize=(5.0 * len(panels), 3.6 * len(multiples)), squeeze=False)
    for i, rest in enumerate(multiples):
        for j, (stage, metrics, data, sensor, what, other) in enumerate(panels):
            ax = axes[i][j]
            for k, second in enumerate(seconds):
                levels = (lambda first: (first,)) if second is None else (lambda first: (first, second) + rest)
                points = [layout.point_at(levels(first)) for first in labels]
                ratios = [d.ci.ratio(stage, PAPER[stage], other, metrics, data, p, sensor) if p is not None else None
                          for p in points]
                shown = [(x, r) for x, r in zip(xs, ratios) if r and math.isfinite(r[0])]
                if not shown:
                    continue
                color = "tab:blue" if second is None else shades(k / max(1, len(seconds) - 1) * 0.85)
                ax.errorbar([x for x, _ in shown], [r[0] for _, r in shown],
                            yerr=[[r[0] - r[1] for _, r in shown], [r[2] - r[0] for _, r in shown]], fmt="-o", ms=3,
                            capsize=3, color=color, label=None if second is None else f"{layout.names[1]} = {second}")
            ax.axhline(1.0, color="k", lw=0.8)
            drawn = [v for line in ax.lines for v in line.get_ydata() if math.isfinite(v) and v > 0]
            if drawn and max(drawn) / min(drawn) > 10:  # ratios across decades; else the ticks read best linear
                ax.set_yscale("log")
            x_axis(ax, d, xs, labels, log_x)
            where = "; ".join(f"{layout.names[f + 2]} = {l}" for f, l in enumerate(rest))
            ax.set_title(f"{PAPER[stage]} against {other}: {what.split(' (')[0]}, RMSE ratio" + (f"\n{where}" if where else ""),
                         fontsize=8)
            if j == 0 and ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=6)
    save(fig, d, "sweep_paired.png", "The paper's method against its best competitor on the same trials: ratio of the "
         "RMSEs with its bootstrap interval (above 1: the paper's method is worse)")


def user_error_figures(d):
    """What users see (target localisation, compass heading) against the first factor, one line per
    level of the second, one panel column per level of the rest (median over trials)."""
    run, layout = d.run, d.layout
    data = localisation_data(run)
    if data is None:
        return
    xs, labels, log_x = layout.x()
    seconds = layout.levels(1) if len(layout.names) > 1 else [None]
    columns = layout.multiples() if len(layout.names) > 1 else [()]
    pipelines = [n for n in run.estimators("pipeline") if n != "uncalibrated"]
    palette = colors(run.estimators("pipeline"))
    metrics = [(TARGET_MEDIAN, 0, "dipole position error, median over poses (m)"), ("heading_error_rms_deg", 1, "S1 heading error (deg)")]
    fig, axes = plt.subplots(len(metrics), len(columns), figsize=(6.0 * len(columns), 4.2 * len(metrics)), squeeze=False)
    line_styles = ["-o", "--s", ":^", "-.v"]
    for j, rest in enumerate(columns):
        for i, (metric, sensor, title) in enumerate(metrics):
            ax = axes[i][j]
            plotted = []
            for n in pipelines:
                for k, second in enumerate(seconds):
                    levels = (lambda first: (first,)) if second is None else (lambda first: (first, second) + rest)
                    points = [layout.point_at(levels(first)) for first in labels]
                    if all(p is None for p in points):
                        continue
                    med = []
                    for p in points:
                        rows = run.select("pipeline", n, metric, data, sensor, p) if p is not None else []
                        med.append(rows[0]["median"] if rows and rows[0]["n"] > 0 else math.nan)
                    label = n if second is None else f"{n}, {layout.names[1]} {second}"
                    ax.plot(xs, med, line_styles[k % len(line_styles)], ms=3, color=palette[n], label=label)
                    plotted += med
            set_scale(ax, plotted)
            x_axis(ax, d, xs, labels, log_x)
            where = "; ".join(f"{layout.names[f + 2]} = {l}" for f, l in enumerate(rest))
            ax.set_title(f"{title}, median" + (f"; {where}" if where else ""), fontsize=9)
            if i == 0 and ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=6)
    save(fig, d, "user_errors.png", f"What users see on '{data}': median over trials of the dipole's position error and "
         "sensor 1's heading error")


def draw(run, ci, layout, out):
    """Every figure of the run into out/figures; returns [(file, caption)] in the report's order."""
    d = Drawing(run, ci, layout, out)
    if run.axes:
        if len(layout.names) == 1:
            one_factor_figures(d)
        else:
            faceted_figures(d)
        paired_sweep(d)
        user_error_figures(d)
    else:
        paper_tables(d)
        errors_and_efficiency(d)
        paired_forest(d)
        rotation_distributions(d)
        pipeline_errors(d)
    return d.figures
