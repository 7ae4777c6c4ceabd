#!/usr/bin/python3
"""Writes results/README.md from the committed outputs in results/<scenario>/.

Usage: scripts/results_readme.py RESULTS_DIR

Sets the simulated paper metrics beside the paper's Tables 1 to 3, then states, from the
measured numbers, which estimator has the smallest error in each stage of each run and where
the paper's estimators (paper_ls, paper_lm, plane_normal, the pipeline labelled "paper") do
badly: more than twice the best error, or more failures. Every sentence is computed from the
files; nothing is typed in by hand except the paper's own figures.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mgtcal_results import ANGLES, COMMON_SD, OFFSETS, REFERENCES, RMSD, Run, fmt  # noqa: E402
from plot_results import PAPER_TABLE1, PAPER_TABLE2, PAPER_TABLE3  # noqa: E402

PAPER = {"intrinsic": "paper_ls", "inter_sensor": "paper_lm", "ins": "plane_normal", "pipeline": "paper"}
# The error each stage is judged by: (metrics, data, sensor or None, unit, what).
JUDGED = {
    "intrinsic": (OFFSETS, "parameters", None, "nT", "offset error"),
    "inter_sensor": (["rotation_error_arcsec"], "parameters", None, "arcsec", "rotation error"),
    "ins": (["rotation_error_arcsec"], "parameters", None, "arcsec", "rotation error"),
}
WORSE = 2.0           # "does badly": at least this many times the best RMSE
FAILURES = 0.05       # ... or failing in at least this fraction of the trials more than the best


def range_text(rows, key="mean"):
    values = [r[key] for r in rows if math.isfinite(r[key])]
    if not values:
        return "-"
    lo, hi = min(values), max(values)
    return fmt(lo, 2) if fmt(lo, 2) == fmt(hi, 2) else f"{fmt(lo, 2)} to {fmt(hi, 2)}"


def paper_comparison(run):
    out = ["## The paper's experiments (`paper/`)", "",
           f"{run.manifest['run']['trials']} simulated trials of `scenarios/paper.yaml`. Simulated figures are the "
           "mean over trials (and the 5 to 95 % range of the per-trial values). \"Before\" is the reference "
           "`uncalibrated` (that stage left at identity, earlier stages exact), \"after\" the paper's estimator "
           "with the earlier stages exact, and \"after, chain\" the paper's whole pipeline (its own stage 1 and "
           "2 estimates upstream).", ""]

    def cell(stage, estimator, metric, data, sensor):
        r = run.select(stage, estimator, metric, data, sensor)
        if not r:
            return "-"
        r = r[0]
        return f"{fmt(r['mean'], 2)} ({fmt(r['p05'], 2)} to {fmt(r['p95'], 2)})"

    intrinsic = (run.data_names("intrinsic", "total_field_sd_nT") or ["intrinsic"])[0]
    out += [f"### Table 1: standard deviation of the total field, nT (on '{intrinsic}')", "",
            "| sensor | paper before | simulated before | paper after | simulated after (paper_ls) |",
            "|---|---|---|---|---|"]
    for v in (1, 2, 3, 4):
        p = PAPER_TABLE1[v]
        out.append(f"| {v} | {p[0]:.2f}, {p[1]:.2f} | {cell('intrinsic', 'uncalibrated', 'total_field_sd_nT', intrinsic, v)} | "
                   f"{p[2]:.2f}, {p[3]:.2f} | {cell('intrinsic', 'paper_ls', 'total_field_sd_nT', intrinsic, v)} |")
    inter = (run.data_names("inter_sensor", "rmsd_x_nT") or ["inter_sensor"])[0]
    out += ["", f"### Table 2: RMSD of the readings to sensor 1 (eq. 36), nT (on '{inter}')", "",
            "| sensors, axis | paper before | simulated before | paper after | simulated after (paper_lm) | "
            "simulated after, chain |", "|---|---|---|---|---|---|"]
    for v in (2, 3, 4):
        for k, a in enumerate("xyz"):
            metric = f"rmsd_{a}_nT"
            out.append(f"| 1-{v}, {a} | {PAPER_TABLE2[v][0][k]:.2f} | {cell('inter_sensor', 'uncalibrated', metric, inter, v)} | "
                       f"{PAPER_TABLE2[v][1][k]:.2f} | {cell('inter_sensor', 'paper_lm', metric, inter, v)} | "
                       f"{cell('pipeline', 'paper', metric, inter, v)} |")
    ins = (run.data_names("ins", "common_sd_e_nT") or ["ins_alignment"])[0]
    out += ["", f"### Table 3: standard deviation per axis in the common frame, nT (on '{ins}')", "",
            "| axis | paper before | simulated before | paper after | simulated after (plane_normal) | "
            "simulated after, chain |", "|---|---|---|---|---|---|"]
    for k, a in enumerate("enu"):
        metric = f"common_sd_{a}_nT"
        out.append(f"| {'xyz'[k]} ({a.upper()}) | {PAPER_TABLE3[0][k]:.2f} | {cell('ins', 'uncalibrated', metric, ins, 0)} | "
                   f"{PAPER_TABLE3[1][k]:.2f} | {cell('ins', 'plane_normal', metric, ins, 0)} | "
                   f"{cell('pipeline', 'paper', metric, ins, 0)} |")
    out += ["", "The paper's axes in Table 3 are not named; they are set here beside east, north and up.", ""]
    out += spread_traps(run, intrinsic, inter, ins)
    return out


def spread_traps(run, intrinsic, inter, ins):
    """The paper's metrics are spreads: set each paper estimator's spread beside the exact calibration's."""
    checks = [("intrinsic", "paper_ls", ["total_field_sd_nT"], intrinsic, "sd of the total field"),
              ("inter_sensor", "paper_lm", RMSD, inter, "RMSD to sensor 1"),
              ("ins", "plane_normal", COMMON_SD, ins, "sd in the common frame")]
    out = ["### The spreads against the truth", ""]
    for stage, estimator, metrics, data, what in checks:
        est = run.pooled(stage, estimator, metrics, data)
        exact = run.pooled(stage, "truth", metrics, data)
        if not est or not exact:
            continue
        relation = "below" if est["mean"] < exact["mean"] else "above"
        out.append(f"- {stage}: {estimator}'s {what} on its calibration data, {fmt(est['mean'], 2)} nT, is {relation} "
                   f"the exact calibration's {fmt(exact['mean'], 2)} nT"
                   + (": the metric rewards fitting the noise, so a small spread is not evidence of accuracy."
                      if relation == "below" else "."))
    out.append("")
    return out


def ranking(run, stage, point=None):
    """[(estimator, pooled)] sorted by RMSE, real estimators only, those with any success."""
    metrics, data, sensor, _, _ = JUDGED[stage]
    out = []
    for e in run.estimators(stage, references=False):
        p = run.pooled(stage, e, metrics, data, point, sensor)
        if p and p["n"] > 0 and math.isfinite(p["rmse"]):
            out.append((e, p))
    return sorted(out, key=lambda t: t[1]["rmse"])


def pipeline_ranking(run, point=None):
    datas = [d for d in run.data_names("pipeline", "tensor_error_rms_nT_per_m") if d.startswith("validation")]
    if not datas:
        return None, []
    d = datas[-1]
    out = []
    for e in run.estimators("pipeline", references=False):
        p = run.pooled("pipeline", e, ["tensor_error_rms_nT_per_m"], d, point, 0)
        if p and p["n"] > 0 and math.isfinite(p["rmse"]):
            out.append((e, p))
    return d, sorted(out, key=lambda t: t[1]["rmse"])


def verdicts(run, point=None):
    """Plain sentences for one run (or one sweep point) from its numbers."""
    lines = []
    for stage, (_, _, _, unit, what) in JUDGED.items():
        ranked = ranking(run, stage, point)
        if not ranked:
            continue
        best, bp = ranked[0]
        order = ", ".join(f"{e} {fmt(p['rmse'], 2)}" for e, p in ranked)
        text = f"{stage}: smallest {what} RMSE **{best}** ({fmt(bp['rmse'], 2)} {unit}; all: {order})"
        paper = dict(ranked).get(PAPER[stage])
        if paper and PAPER[stage] != best:
            ratio = paper["rmse"] / bp["rmse"] if bp["rmse"] > 0 else math.inf
            text += f"; the paper's {PAPER[stage]} is {fmt(ratio, 1)} times the best"
        elif PAPER[stage] in run.estimators(stage) and not paper:
            text += f"; the paper's {PAPER[stage]} never succeeded"
        bound = bp["bound"]
        if math.isfinite(bound):
            text += f"; Cramer-Rao bound {fmt(bound, 2)} {unit}"
        lines.append(text + ".")
    d, ranked = pipeline_ranking(run, point)
    if ranked:
        best, bp = ranked[0]
        order = ", ".join(f"{e} {fmt(p['rmse'], 2)}" for e, p in ranked)
        lines.append(f"whole calibration: smallest tensor error on {d} **{best}** ({fmt(bp['rmse'], 2)} nT/m; "
                     f"all: {order}; exact calibration "
                     f"{fmt((run.pooled('pipeline', 'truth', ['tensor_error_rms_nT_per_m'], d, point, 0) or {}).get('rmse'), 2)}).")
    return lines


def bad_cases(run):
    """Where the paper's estimators are at least WORSE times the best, or fail more often."""
    out = []
    for point in run.points:
        where = ", ".join(run.labels[point]) if run.axes else "the paper scenario"
        for stage, (_, _, _, unit, what) in JUDGED.items():
            ranked = ranking(run, stage, point)
            paper_name = PAPER[stage]
            if paper_name not in run.estimators(stage):
                continue
            metrics, data, sensor, _, _ = JUDGED[stage]
            paper = run.pooled(stage, paper_name, metrics, data, point, sensor)
            if not ranked or paper is None:
                continue
            best, bp = ranked[0]
            if paper["n"] == 0:
                out.append(f"{where}: {paper_name} ({stage}) fails in every trial; {best} reaches "
                           f"{fmt(bp['rmse'], 2)} {unit}.")
                continue
            ratio = paper["rmse"] / bp["rmse"] if bp["rmse"] > 0 else math.inf
            if best != paper_name and ratio >= WORSE:
                out.append(f"{where}: {paper_name} ({stage}) {what} RMSE {fmt(paper['rmse'], 2)} {unit}, "
                           f"{fmt(ratio, 1)} times {best}'s {fmt(bp['rmse'], 2)}.")
            if paper["failure_rate"] >= bp["failure_rate"] + FAILURES:
                out.append(f"{where}: {paper_name} ({stage}) fails in {fmt(100 * paper['failure_rate'], 1)} % of the "
                           f"trials, {best} in {fmt(100 * bp['failure_rate'], 1)} %.")
    return out


def main(results):
    runs = [Run(os.path.join(results, d)) for d in sorted(os.listdir(results))
            if os.path.exists(os.path.join(results, d, "summary.csv"))]
    lines = ["# Results of the shipped scenarios", "",
             "Generated by `scripts/make_results.sh` (do not edit by hand): each `results/<scenario>/` holds the "
             "outputs of `mgtcal run` or `mgtcal sweep` on `scenarios/<scenario>.yaml` (`summary.csv`, "
             "`failures.csv`, `timing.csv`, `manifest.json`, per-point files), a `report.md` and its figures.",
             "",
             "How to read the numbers: each stage's estimators are scored on the same simulated data with the true "
             "calibration of the earlier stages (which isolates each estimator's own error); the pipelines are "
             "scored end to end. Errors are against the simulation's truth; RMSE is pooled over sensors and axes. "
             "The Cramer-Rao bound is for unbiased estimators of each stage's measurement model at the true "
             "parameters (`app/crlb.hpp`); efficiency = RMSE / bound.", ""]
    paper = [r for r in runs if r.name == "paper"]
    if paper:
        lines += paper_comparison(paper[0])
    lines += ["## Who wins where", ""]
    for run in runs:
        lines.append(f"### {run.name}: {run.description} ([report]({os.path.basename(run.folder)}/report.md))")
        lines.append("")
        if run.axes:
            for p in run.points:
                lines.append(f"- **{', '.join(dict.fromkeys(run.labels[p]))}**")
                lines += [f"  - {v}" for v in verdicts(run, p)]
        else:
            lines += [f"- {v}" for v in verdicts(run)]
        lines.append("")
    lines += ["## Where the paper's method does badly", "",
              f"Every case where a paper estimator's error is at least {WORSE:g} times the best estimator's, or where "
              f"it fails in at least {100 * FAILURES:g} % more of the trials:", ""]
    cases = []
    for run in runs:
        cases += [f"- {run.name}, {c}" for c in bad_cases(run)]
    lines += cases if cases else ["- none"]
    lines.append("")
    with open(os.path.join(results, "README.md"), "w") as f:
        f.write("\n".join(lines))
    print(f"{results}/README.md: {len(runs)} run(s), {len(cases)} bad case(s)")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
