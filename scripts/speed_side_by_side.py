#!/usr/bin/python3
"""Times two mgtcal programs side by side: CPU milliseconds per trial on the same workloads.

Usage: scripts/speed_side_by_side.py --ref BIN --new BIN [--ref-label TEXT] [--new-label TEXT]
                                     [--workload FILE]... [--trials N] [--repetitions R] [--out DIR]
  --ref, --new    the two mgtcal programs (scripts/compare_speed.sh builds them from a commit and
                  from the working tree and calls this)
  --ref-label, --new-label   what each program was built from (commit, modified files), recorded
  --workload      scenario file run by both, repeatable; default bench/workloads/reference.yaml
                  (the reference workload) and scenarios/paper.yaml
  --trials        trials per timed run of every workload; default 1000 for the reference workload
                  and for --workload files, 300 for scenarios/paper.yaml: 5 to 7 s of CPU per run of
                  5a72aac, enough that its start-up, 40 to 70 ms, weighs little
  --repetitions   timed runs per program and workload; default 7
  --out           folder of speed_comparison.md and speed_comparison.json; default results/bench

Each timed run is `mgtcal run FILE --trials N --threads 1 --quiet --out <fresh folder>`. Its CPU
time is the child's user + system time (getrusage of the waited-for child, microseconds), start-up
included and nothing subtracted; CPU ms per trial = CPU time / N. The programs alternate within a
repetition and the order flips from one repetition to the next (ref, new; new, ref; ...), so a
slow spell of the machine falls on both. Each repetition also runs both with --trials 1: that run's
CPU time is the start-up cost plus one trial, shown so a reader can judge how much of a figure is
start-up; the marginal cost per trial is (median CPU(N) - median CPU(1)) / (N - 1).

Reported per workload: the median, min and max over repetitions of each program's CPU ms per trial,
the ratio of the medians (ref / new, above 1: new is faster), the median and range of the ratios
of the two runs of each repetition (a pair a few seconds apart, so a slow spell of the machine
cancels in it), the 1-trial run, the marginal ratio; and for the machine: cores, CPU model, the load average
before, sampled every second during, and after, and the CPU time other processes used meanwhile
(from /proc/stat). Exits non-zero if any run fails.
"""
import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_WORKLOADS = {"bench/workloads/reference.yaml": 1000, "scenarios/paper.yaml": 300}  # file: trials
DEFAULT_TRIALS = 1000


def cpu_s(who=resource.RUSAGE_CHILDREN):
    """User + system CPU seconds of the waited-for children (or of this process: RUSAGE_SELF)."""
    u = resource.getrusage(who)
    return u.ru_utime + u.ru_stime


def busy_s():
    """CPU seconds the whole machine has been busy (all cores), from /proc/stat."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    user, nice, system, _idle, _iowait, irq, softirq, steal = fields[:8]
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def loadavg():
    with open("/proc/loadavg") as f:
        return f.read().split()


class LoadSampler(threading.Thread):
    """Reads /proc/loadavg every second: the 1-minute load and the runnable tasks (less the sampler,
    so the timed run itself is counted)."""

    def __init__(self):
        super().__init__(daemon=True)
        self.load1, self.runnable = [], []
        self.stop = threading.Event()

    def run(self):
        while not self.stop.is_set():
            fields = loadavg()
            self.load1.append(float(fields[0]))
            self.runnable.append(int(fields[3].split("/")[0]) - 1)
            self.stop.wait(1.0)


def stats(values):
    return {"median": statistics.median(values), "mean": statistics.fmean(values), "min": min(values),
            "max": max(values), "samples": len(values)}


def timed_run(program, workload, trials, scratch):
    """CPU seconds and wall seconds of one `mgtcal run`, in a fresh output folder (an existing one
    would be resumed, not run)."""
    out = tempfile.mkdtemp(dir=scratch)
    command = [program, "run", workload, "--trials", str(trials), "--threads", "1", "--quiet", "--out", out]
    cpu0, wall0 = cpu_s(), time.monotonic()
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall, cpu = time.monotonic() - wall0, cpu_s() - cpu0
    shutil.rmtree(out)
    if done.returncode != 0:
        sys.exit(f"speed_side_by_side.py: {' '.join(command)} failed (exit {done.returncode}):\n{done.stderr}")
    return cpu, wall


def measure(programs, workloads, repetitions, scratch):
    """Per workload (file: trials) and program: CPU and wall seconds of each timed run and each
    1-trial run."""
    runs = {w: {who: {"cpu_s": [], "wall_s": [], "one_trial_cpu_s": []} for who in programs} for w in workloads}
    for rep in range(repetitions):
        order = list(programs) if rep % 2 == 0 else list(reversed(programs))
        for w, trials in workloads.items():
            for who in order:
                cpu, wall = timed_run(programs[who], w, trials, scratch)
                runs[w][who]["cpu_s"].append(cpu)
                runs[w][who]["wall_s"].append(wall)
                print(f"  repetition {rep + 1}/{repetitions} {os.path.relpath(w, ROOT)} {who}: "
                      f"{1e3 * cpu / trials:.3f} CPU ms/trial", file=sys.stderr)
            for who in order:
                runs[w][who]["one_trial_cpu_s"].append(timed_run(programs[who], w, 1, scratch)[0])
    return runs


def workload_result(runs, trials):
    out = {}
    for who, r in runs.items():
        ms = [1e3 * c / trials for c in r["cpu_s"]]
        marginal = 1e3 * (statistics.median(r["cpu_s"]) - statistics.median(r["one_trial_cpu_s"])) / (trials - 1)
        out[who] = dict(r, cpu_ms_per_trial=stats(ms), one_trial_run_cpu_ms=stats(
            [1e3 * c for c in r["one_trial_cpu_s"]]), marginal_cpu_ms_per_trial=marginal,
            wall_ms_per_trial_median=1e3 * statistics.median(r["wall_s"]) / trials)
    ref, new = out["ref"], out["new"]
    paired = [a / b for a, b in zip(ref["cpu_s"], new["cpu_s"])]
    out["trials"] = trials
    out["ratio"] = ref["cpu_ms_per_trial"]["median"] / new["cpu_ms_per_trial"]["median"]
    out["ratio_per_repetition"] = stats(paired)
    out["marginal_ratio"] = ref["marginal_cpu_ms_per_trial"] / new["marginal_cpu_ms_per_trial"]
    return out


def ms_cell(program):
    c = program["cpu_ms_per_trial"]
    return f"{c['median']:.3f} [{c['min']:.3f} to {c['max']:.3f}]"


def markdown(report):
    m, s = report["machine"], report["settings"]
    lines = ["# Speed comparison: CPU per trial, side by side", "",
             f"Generated by `scripts/speed_side_by_side.py` on {report['finished_utc']}.",
             "",
             f"- ref: {report['ref']['label']} (`{report['ref']['program']}`)",
             f"- new: {report['new']['label']} (`{report['new']['program']}`)",
             f"- {s['repetitions']} repetitions of `mgtcal run FILE --trials N --threads 1 --quiet`, "
             "the two programs alternating, the order flipped every repetition",
             "- CPU = the child's user + system time, start-up included, divided by N; median over the "
             "repetitions [min to max]; ratio = ref median / new median (above 1: new is faster); paired = the "
             "ratios of the two runs of each repetition, median [min to max]",
             "- 1-trial run: CPU ms of `--trials 1` (start-up plus one trial), median; marginal = (median CPU of the "
             "N-trial run - median CPU of the 1-trial run) / (N - 1)", "",
             "| workload | N | ref CPU ms/trial | new CPU ms/trial | ratio | paired | 1-trial run ref, new (ms) | "
             "marginal ms/trial ref, new | marginal ratio |",
             "|---|---|---|---|---|---|---|---|---|"]
    for w, r in report["workloads"].items():
        ref, new, paired = r["ref"], r["new"], r["ratio_per_repetition"]
        lines.append(f"| `{w}` | {r['trials']} | {ms_cell(ref)} | {ms_cell(new)} | {r['ratio']:.2f} | "
                     f"{paired['median']:.2f} [{paired['min']:.2f} to {paired['max']:.2f}] | "
                     f"{ref['one_trial_run_cpu_ms']['median']:.1f}, {new['one_trial_run_cpu_ms']['median']:.1f} | "
                     f"{ref['marginal_cpu_ms_per_trial']:.3f}, {new['marginal_cpu_ms_per_trial']:.3f} | "
                     f"{r['marginal_ratio']:.2f} |")
    d = m["load1_during"]
    q = m["runnable_during"]
    lines += ["", "Machine:", "",
              f"- {m['nproc']} cores, {m['cpu_model']}, {m['kernel']}",
              f"- load average (1, 5, 15 min) before {m['loadavg_before']}, after {m['loadavg_after']}; 1-minute load "
              f"during, every second: {d['min']:.2f} to {d['max']:.2f} (mean {d['mean']:.2f}, {d['samples']} samples)",
              f"- runnable tasks (the timed run included), every second: {q['min']} to {q['max']} (mean {q['mean']:.2f})",
              f"- other processes used {m['other_processes_cores_mean']:.2f} cores on average during the "
              f"{m['measurement_wall_s']:.0f} s of measurements (machine busy time from /proc/stat less this "
              "measurement's own)", ""]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ref", required=True)
    parser.add_argument("--new", required=True)
    parser.add_argument("--ref-label", default="")
    parser.add_argument("--new-label", default="")
    parser.add_argument("--workload", action="append")
    parser.add_argument("--trials", type=int)
    parser.add_argument("--repetitions", type=int, default=7)
    parser.add_argument("--out", default=os.path.join(ROOT, "results", "bench"))
    args = parser.parse_args()
    if (args.trials is not None and args.trials < 2) or args.repetitions < 1:
        sys.exit("speed_side_by_side.py: --trials must be at least 2 and --repetitions at least 1")
    programs = {"ref": os.path.abspath(args.ref), "new": os.path.abspath(args.new)}
    if args.workload:
        workloads = {os.path.abspath(w): args.trials or DEFAULT_TRIALS for w in args.workload}
    else:
        workloads = {os.path.join(ROOT, w): args.trials or n for w, n in DEFAULT_WORKLOADS.items()}
    for path in list(programs.values()) + list(workloads):
        if not os.path.isfile(path):
            sys.exit(f"speed_side_by_side.py: {path} not found")

    sampler = LoadSampler()
    load_before = " ".join(loadavg()[:3])
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    busy0, own0, wall0 = busy_s(), cpu_s() + cpu_s(resource.RUSAGE_SELF), time.monotonic()
    sampler.start()
    with tempfile.TemporaryDirectory(prefix="mgtcal_speed_") as scratch:
        runs = measure(programs, workloads, args.repetitions, scratch)
    sampler.stop.set()
    sampler.join()
    own = cpu_s() + cpu_s(resource.RUSAGE_SELF) - own0
    wall = time.monotonic() - wall0
    others = max(0.0, busy_s() - busy0 - own) / wall

    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
    report = {
        "ref": {"program": programs["ref"], "label": args.ref_label},
        "new": {"program": programs["new"], "label": args.new_label},
        "settings": {"repetitions": args.repetitions, "threads": 1},
        "started_utc": started,
        "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "machine": {"nproc": os.cpu_count(), "cpu_model": cpu, "kernel": f"{platform.system()} {platform.release()}",
                    "loadavg_before": load_before, "loadavg_after": " ".join(loadavg()[:3]),
                    "load1_during": stats(sampler.load1), "runnable_during": stats(sampler.runnable),
                    "other_processes_cores_mean": others, "measurement_wall_s": wall},
        "workloads": {os.path.relpath(w, ROOT): workload_result(runs[w], n) for w, n in workloads.items()},
    }
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "speed_comparison.json"), "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")
    text = markdown(report)
    with open(os.path.join(args.out, "speed_comparison.md"), "w") as f:
        f.write(text)
    print(text)
    print(f"wrote {args.out}/speed_comparison.md and speed_comparison.json", file=sys.stderr)


if __name__ == "__main__":
    main()
