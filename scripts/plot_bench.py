#!/usr/bin/python3
"""Tables and the scaling plot for the benchmark results that scripts/run_bench.sh writes.

Usage: scripts/plot_bench.py RESULTS_DIR   (default results/bench)

Reads RESULTS_DIR/benchmarks.json (Google Benchmark), accuracy.json (mgtcal_solver_accuracy) and
machine.json, and writes RESULTS_DIR/README.md and RESULTS_DIR/time_vs_poses.png.

Times per solve are CPU times of the solving thread (less disturbed than wall time when others
share the machine); the runner's rates are wall-clock. With repetitions the median is used.
The per-pose slope is the least-squares line t = a + b N over the pose counts, beside Google
Benchmark's own fit t = c N.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import ScalarFormatter  # noqa: E402

SOLVERS = ["ceres", "ceres_analytic", "nlopt_sbplx", "nlopt_neldermead", "nlopt_lbfgs"]
PAPER_SOLVER = "ceres"
# The paper's method of each stage, the reference of the "vs paper" speed-up.
PAPER_METHOD = {"Stage1": ("paper_ls", ""), "Stage2": ("paper_lm", "ceres"), "Stage3": ("plane_normal", "ceres")}
STAGE_TITLES = {"Stage1": "Stage 1: intrinsic", "Stage2": "Stage 2: inter-sensor", "Stage3": "Stage 3: INS alignment"}
SHARED = {"Stage1": "ml", "Stage2": "paper_lm", "Stage3": "plane_normal"}
US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
ITERATIONS_ARE = {"ceres": "LM iterations", "nlopt": "cost evaluations", "closed": "-"}


def split_name(family):
    """BM_Stage2_paper_lm_nlopt_sbplx -> ("Stage2", "paper_lm", "nlopt_sbplx")."""
    _, stage, rest = family.split("_", 2)
    for solver in sorted(SOLVERS, key=len, reverse=True):
        if rest.endswith("_" + solver):
            return stage, rest[: -len(solver) - 1], solver
    return stage, rest, ""


def label(estimator, solver):
    return estimator + (" / " + solver if solver else " (closed form)")


class Results:
    def __init__(self, folder):
        with open(os.path.join(folder, "benchmarks.json")) as f:
            self.bench = json.load(f)
        with open(os.path.join(folder, "accuracy.json")) as f:
            self.accuracy = json.load(f)
        with open(os.path.join(folder, "machine.json")) as f:
            self.machine = json.load(f)
        context = self.bench["context"]
        self.paper_poses = json.loads(context["mgtcal_paper_poses"])  # stage -> poses of the paper's plan
        self.sweeps = json.loads(context["mgtcal_sweeps"])            # stage -> sweeps of its plans
        runs = self.bench["benchmarks"]
        aggregated = any(r.get("aggregate_name") == "median" for r in runs)
        self.runs = {}      # run name -> its median over repetitions, or its single run
        self.cv = {}        # run name -> coefficient of variation over repetitions (CPU and real time)
        self.rates = {}     # run name -> items per second of each repetition
        self.big_o = {}     # family -> Google Benchmark's fitted c of t = c N (CPU, us per pose)
        for r in runs:
            kind = r.get("aggregate_name")
            if kind == "BigO":
                self.big_o[r["run_name"]] = r["cpu_coefficient"] * US[r["time_unit"]]
            elif kind == "cv":
                self.cv[r["run_name"]] = r
            if r["run_type"] == "iteration" and "items_per_second" in r:
                self.rates.setdefault(r["run_name"], []).append(r["items_per_second"])
            elif (kind == "median") if aggregated else (r["run_type"] == "iteration"):
                self.runs[r["run_name"]] = r
        self.scaling = {}   # family -> sorted [(poses, cpu us, run)]
        for name, r in self.runs.items():
            if "/poses:" in name:
                family, poses = name.split("/poses:")
                self.scaling.setdefault(family, []).append((int(poses), cpu_us(r), r))
        for points in self.scaling.values():
            points.sort(key=lambda p: p[0])

    def at(self, family, poses):
        return next((p for p in self.scaling.get(family, []) if p[0] == poses), None)


def cpu_us(run):
    return run["cpu_time"] * US[run["time_unit"]]


def real_ms(run):
    return run["real_time"] * US[run["time_unit"]] / 1e3


def line_fit(points):
    """Least squares y = a + b x through the (x, y, ...) points; returns (a, b)."""
    n = len(points)
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return my - b * mx, b


def growth_exponent(points, from_poses):
    """p of t ~ N^p, least squares in log-log over the counts from the paper's up (where fixed costs
    matter least); 1 is linear growth."""
    logs = [(math.log(n), math.log(t)) for n, t, _ in points if n >= from_poses and t > 0]
    if len(logs) < 2:
        return None
    return line_fit(logs)[1]


def fmt(value, digits=3):
    """Significant digits, without an exponent below 1e6 (times in us, rates)."""
    if value is None:
        return "-"
    if value == 0:
        return "0"
    if 1e-3 <= abs(value) < 1e6:
        text = f"{float(f'{value:.{digits}g}'):,.6f}".rstrip("0").rstrip(".")
        return text
    return f"{value:.{digits - 1}e}"


def ratio(value):
    return "-" if value is None else fmt(value, 2) + "x"


def families_by_stage(results):
    out = {}
    for family in results.scaling:
        stage, estimator, solver = split_name(family)
        out.setdefault(stage, []).append((estimator, solver, family))
    for stage in out:
        out[stage].sort(key=lambda e: (e[0], SOLVERS.index(e[1]) if e[1] else -1))
    return out


def time_table(results):
    lines = ["| Stage | Estimator / solver | Poses | Time per solve (us) | vs same estimator with ceres |"
             " vs the paper's method | Status | Iterations |",
             "|---|---|---:|---:|---:|---:|---|---:|"]
    for stage, entries in sorted(families_by_stage(results).items()):
        poses = results.paper_poses[stage]
        paper_family = "BM_%s_%s" % (stage, "_".join(x for x in PAPER_METHOD[stage] if x))
        paper = results.at(paper_family, poses)
        for estimator, solver, family in entries:
            point = results.at(family, poses)
            if point is None:
                continue
            same = results.at("BM_%s_%s_%s" % (stage, estimator, PAPER_SOLVER), poses) if solver else None
            vs_same = same[1] / point[1] if same else None
            vs_paper = paper[1] / point[1] if paper else None
            run = point[2]
            lines.append("| %s | %s | %d | %s | %s | %s | %s | %s |" % (
                stage, label(estimator, solver), poses, fmt(point[1]),
                ratio(vs_same), ratio(vs_paper),
                run.get("label", ""), fmt(run.get("solver_iterations"), 4)))
    return lines


def slope_table(results):
    lines = ["| Stage | Estimator / solver | Poses | Time at fewest / most poses (us) | Fit a + b N: a (us) |"
             " b (us per pose) | Google Benchmark c N: c (us per pose) | Exponent p, t ~ N^p (from the paper's"
             " count up) | Usable at every count |",
             "|---|---|---|---:|---:|---:|---:|---:|---|"]
    for stage, entries in sorted(families_by_stage(results).items()):
        for estimator, solver, family in entries:
            points = results.scaling[family]
            a, b = line_fit(points)
            usable = all(p[2].get("usable", 0) >= 0.5 for p in points)
            failed = [str(p[0]) for p in points if p[2].get("usable", 0) < 0.5]
            lines.append("| %s | %s | %d-%d | %s / %s | %s | %s | %s | %s | %s |" % (
                stage, label(estimator, solver), points[0][0], points[-1][0], fmt(points[0][1]),
                fmt(points[-1][1]), fmt(a), fmt(b), fmt(results.big_o.get(family)),
                fmt(growth_exponent(points, results.paper_poses[stage]), 2),
                "yes" if usable else "no at " + ", ".join(failed)))
    return lines


def run_at_threads(results, family, threads):
    """The run of `family` on that many threads (the name carries "threads:N" when several are run)."""
    return next((r for name, r in results.runs.items()
                 if name.split("/")[0] == family and "threads:%d" % threads in name.split("/")), None)


def efficiency(rates):
    """(rate at 2 threads / rate at 1) / 2, or None."""
    return rates[2] / rates[1] / 2 if rates.get(1) and rates.get(2) else None


def whole_table(results):
    lines = ["| Benchmark | What | Time per trial, 1 thread (ms) | Trials per second, 1 / 2 threads at once |"
             " Efficiency on 2 threads |", "|---|---|---:|---:|---:|"]
    what = {"BM_Sim_GenerateTrial": "simulate one paper-sized trial (all five experiments)",
            "BM_Pipeline_paper": "paper_ls + paper_lm + plane_normal on one trial",
            "BM_Pipeline_ml_kabsch_wahba": "ml + kabsch + wahba on one trial"}
    for family, text in what.items():
        rates = {t: r["items_per_second"] for t in (1, 2) if (r := run_at_threads(results, family, t))}
        single = run_at_threads(results, family, 1) or results.runs.get(family)
        if single is None:
            continue
        lines.append("| %s | %s | %s | %s | %s |" % (
            family, text, fmt(real_ms(single)), " / ".join(fmt(rates[t]) for t in sorted(rates)) or "-",
            fmt(efficiency(rates))))
    return lines


def runner_table(results):
    rates = {}
    lines = ["| Threads | Trials per second (wall) | Wall time per call (ms) | CPU time / wall time |"
             " Spread over repetitions (cv of wall time) |",
             "|---:|---:|---:|---:|---:|"]
    for threads in (1, 2):
        run = run_at_threads(results, "BM_Runner_paper", threads)
        if run is None:
            continue
        rates[threads] = run["items_per_second"]
        cv = results.cv.get(run["run_name"])
        lines.append("| %d | %s | %s | %s | %s |" % (
            threads, fmt(rates[threads]), fmt(real_ms(run)), fmt(run["cpu_time"] / run["real_time"]),
            fmt(100 * cv["real_time"], 2) + " %" if cv else "-"))
    return lines, rates, efficiency(rates)


def accuracy_table(results):
    acc = results.accuracy
    lines = ["| Objective | Solver | Median / max excess cost | Off the minimum | Not converged |"
             " Statuses | Iterations median (max) | Iterations are | Median time (us) |",
             "|---|---|---:|---:|---:|---|---:|---|---:|"]
    for objective in acc["objectives"]:
        for s in objective["solvers"]:
            excess = s["relative_excess_cost"]
            statuses = ", ".join("%s %d" % kv for kv in sorted(s["statuses"].items()))
            lines.append("| %s | %s | %s / %s | %d / %d | %d / %d | %s | %s (%s) | %s | %s |" % (
                objective["objective"], label(s["estimator"], "" if s["solver"] == "closed_form" else s["solver"]),
                fmt(excess.get("median"), 2), fmt(excess.get("max"), 2), s["off_minimum"], acc["problems"],
                s["failures"], acc["problems"], statuses, fmt(s["iterations"]["median"], 4),
                fmt(s["iterations"]["max"], 5), ITERATIONS_ARE[s["solver"].split("_")[0]], fmt(s["time_us"]["median"])))
    return lines


def plot_family(ax, points, name):
    """Time against poses; a cross marks a count whose timed solve gave no usable answer."""
    line, = ax.loglog([p[0] for p in points], [p[1] for p in points], marker="o", ms=3, label=name)
    failed = [p for p in points if p[2].get("usable", 0) < 0.5]
    if failed:
        ax.plot([p[0] for p in failed], [p[1] for p in failed], "x", ms=9, mew=2, color=line.get_color())


def plot(results, path):
    by_stage = families_by_stage(results)
    stages = sorted(by_stage)
    fig, axes = plt.subplots(2, len(stages), figsize=(5.2 * len(stages), 9), squeeze=False)
    for column, stage in enumerate(stages):
        top, bottom = axes[0][column], axes[1][column]
        for estimator, solver, family in by_stage[stage]:
            points = results.scaling[family]
            if solver in ("", PAPER_SOLVER):
                plot_family(top, points, label(estimator, solver))
            if estimator == SHARED[stage]:
                plot_family(bottom, points, solver)
        top.set_title("%s (%d poses in the paper)\nestimators (iterative ones with ceres)" % (
            STAGE_TITLES[stage], results.paper_poses[stage]), fontsize=10)
        bottom.set_title("%s: the same objective, every solver" % SHARED[stage], fontsize=10)
        for ax in (top, bottom):
            ax.axvline(results.paper_poses[stage], color="grey", lw=0.8, ls=":")
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.set_xlabel("poses")
            ax.set_ylabel("CPU time per solve (us)")
            ax.grid(True, which="both", lw=0.3)
            ax.legend(fontsize=8)
    fig.suptitle("Time per solve against the number of poses (dotted: the paper's count; x: no usable answer)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def repeatability(results):
    """Median and 90th percentile over the scaling benchmarks of the CPU time's cv over repetitions."""
    cvs = sorted(results.cv[name]["cpu_time"] for name in results.cv if "/poses:" in name)
    if not cvs:
        return None
    return cvs[len(cvs) // 2], cvs[int(0.9 * (len(cvs) - 1))]


def machine_lines(results):
    m = results.machine
    ctx = results.bench["context"]
    during = m["load1_during"]
    return [
        "- %d cores (%s), %s" % (m["nproc"], m["cpu_model"], m["kernel"]),
        "- %s, CMake build type %s (Google Benchmark library: %s build)" % (
            m["compiler_version"], m["cmake_build_type"], ctx.get("library_build_type", "?")),
        "- commit %s%s, measured %s to %s" % (
            m["commit"][:12], " with %d tracked files modified" % m["modified_tracked_files"]
            if m["modified_tracked_files"] else "", m["started_utc"], m["finished_utc"]),
        "- load average (1, 5, 15 min) before: %s; after: %s; 1-min load during the run: %s to %s, mean %s "
        "(%d samples)" % (" ".join(m["loadavg_before"].split()[:3]), " ".join(m["loadavg_after"].split()[:3]),
                          fmt(during["min"]), fmt(during["max"]), fmt(during["mean"]), during["samples"]),
        "- compiler processes (cc1plus) running before / after: %d / %d" % (
            m["compilers_running_before"], m["compilers_running_after"]),
        "- Google Benchmark: min time %s s per benchmark, %s" % (
            m["min_time_s"], "medians of %d repetitions" % m["repetitions"] if m["repetitions"] > 1
            else "one repetition"),
    ] + ([] if repeatability(results) is None else [
        "- repeatability: the CPU time per solve varies between repetitions by a coefficient of variation of "
        "%s %% (median over the solver benchmarks; 90th percentile %s %%)" % tuple(
            fmt(100 * v, 2) for v in repeatability(results))])


def readme(results, path):
    runner_lines, rates, runner_efficiency = runner_table(results)
    m = results.machine
    busy = m["load1_during"]["mean"] > m["nproc"] or m["compilers_running_before"] > 0
    out = ["# Benchmarks", "",
           "Written by `scripts/run_bench.sh` (which builds, runs `mgtcal_bench` and `mgtcal_solver_accuracy`, and "
           "calls `scripts/plot_bench.py`). Raw numbers: `benchmarks.json` (Google Benchmark), `accuracy.json`, "
           "`machine.json`.", "", "## Machine", ""] + machine_lines(results) + [""]
    if busy:
        out += ["**The machine was shared while these numbers were taken**: the load average exceeded the core "
                "count or other compilations were running. CPU times per solve are less affected than wall "
                "times, but cache and memory contention still inflate them; the runner's wall-clock rates and "
                "its parallel efficiency are affected most. Ratios between solvers (measured interleaved, "
                "under the same load) are more reliable than absolute times.", ""]
        if m.get("sched_autogroup_enabled"):
            out += ["The kernel's autogroup scheduling is on: CPU time is shared out per session, so while "
                    "other sessions are busy the runner's second thread shares this session's share instead of "
                    "adding a core (see CPU time / wall time in the runner table).", ""]
    out += ["## Time per solve, paper-sized data", "",
            "Each estimator on the same seeded trial (kSeed, trial 0) of the paper's default simulation, noise "
            "on, its input prepared with the true upstream calibration; only `estimate()` is timed. Speed-ups "
            "are time of the reference / time of the row (above 1: faster). Status and iterations are those "
            "of the timed solve (for NLopt the iterations are cost evaluations).", ""]
    out += time_table(results) + [""]
    ranges = []
    for stage in sorted(results.sweeps):
        counts = sorted({p[0] for family, points in results.scaling.items() if family.startswith("BM_" + stage)
                         for p in points})
        if counts:
            ranges.append("%s: %d sweeps, %d to %d poses in all" % (stage, results.sweeps[stage], counts[0], counts[-1]))
    out += ["## Growth with the number of poses", "",
            "The paper's plan of each stage with a finer or coarser table step (%s); the paper's own plan is "
            "one of the points. The fit is least squares over every pose count. The last column names the "
            "counts at which the timed solve returned no usable answer: its time there is not a successful "
            "solve's. `time_vs_poses.png` plots the same "
            "data." % "; ".join(ranges), "", "![time against poses](time_vs_poses.png)", ""]
    out += slope_table(results) + [""]
    out += ["## Simulator and whole calibration, per trial", "",
            "Wall time at 1 thread. The pipelines also run on 2 threads at once, each calibrating its own "
            "copy of the trial: nothing is shared, so their efficiency on 2 threads is what this machine "
            "itself allows, the yardstick for the runner's below.", ""] + whole_table(results) + [""]
    out += ["## Runner: the paper scenario (scenarios/paper.yaml, every estimator and both pipelines scored)", ""]
    runner = run_at_threads(results, "BM_Runner_paper", 1)
    out += runner_lines + ["", "Median of %d measurements per thread count, each of at least 3 s of runner calls "
                               "(24 trials per call)." % runner["repetitions"] if runner else "", ""]
    if runner_efficiency is not None:
        one = results.rates[run_at_threads(results, "BM_Runner_paper", 1)["run_name"]]
        two = results.rates[run_at_threads(results, "BM_Runner_paper", 2)["run_name"]]
        out += ["Parallel efficiency (rate at 2 threads / rate at 1) / 2 = **%s** (speed-up %sx); from the "
                "slowest and fastest measurements of each, it lies between %s and %s." % (
                    fmt(runner_efficiency), fmt(rates[2] / rates[1]), fmt(min(two) / max(one) / 2),
                    fmt(max(two) / min(one) / 2)), ""]
    out += ["## Accuracy beside speed", "",
            "%d seeded paper-sized problems per objective (trials 0 to %d), every solver from the estimator's "
            "own start. Excess cost = final cost / lowest final cost of any solver on that problem - 1. Off "
            "the minimum: excess above %g (every solver is asked for a relative decrease of 1e-14) or no "
            "finite cost. Not converged: the estimator's status is not Converged (it includes the "
            "estimator's own verdicts, e.g. IllConditioned, and plane_normal's rejection of a mirror "
            "minimum). NLopt reports no iteration count: its iterations are cost evaluations (for L-BFGS "
            "each with a gradient)." % (results.accuracy["problems"], results.accuracy["problems"] - 1,
                                        results.accuracy["off_minimum_threshold"]), ""]
    out += accuracy_table(results) + [""]
    with open(path, "w") as f:
        f.write("\n".join(out))


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "results", "bench")
    results = Results(folder)
    plot(results, os.path.join(folder, "time_vs_poses.png"))
    readme(results, os.path.join(folder, "README.md"))


if __name__ == "__main__":
    main()
