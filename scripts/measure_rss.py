#!/usr/bin/python3
"""Peak memory against the trial count.

Runs `mgtcal run scenarios/paper.yaml` with a small and a large number of trials under
/usr/bin/time -v and writes their peak resident set sizes and the ratio of their medians to
results/bench/rss.json (scripts/plot_bench.py reports it). The runner keeps only a few trials per
thread in flight, so the peak should not grow with the trial count. The peak of the same command
varies from one run to the next (23 to 33 MiB for 10,000 trials on a shared 2-core machine,
probably the allocator's per-thread arenas, which depend on the threads' timing): --repeats runs
each size several times. Does not build: run scripts/build.sh first.

Usage: scripts/measure_rss.py [--build-dir DIR] [--trials-small N] [--trials-large N] [--threads N]
                              [--repeats N]
The large run takes 2 to 3 minutes on 2 cores at its default of 10,000 trials.
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
SCENARIO = "scenarios/paper.yaml"


def loadavg():
    with open("/proc/loadavg") as f:
        return f.read().strip()


def seconds(clock):
    """'h:mm:ss' or 'm:ss.ss' -> seconds."""
    total = 0.0
    for part in clock.split(":"):
        total = 60 * total + float(part)
    return total


def measure(mgtcal, trials, threads, scratch):
    """One run under /usr/bin/time -v: (peak RSS in kB, wall s, CPU s)."""
    report = os.path.join(scratch, "time")
    out = tempfile.mkdtemp(dir=scratch)
    subprocess.run(["/usr/bin/time", "-v", "-o", report, mgtcal, "run", os.path.join(ROOT, SCENARIO), "--trials",
                    str(trials), "--threads", str(threads), "--quiet", "--out", out], check=True,
                   stdout=subprocess.DEVNULL)
    with open(report) as f:
        fields = dict(line.strip().rsplit(": ", 1) for line in f if ": " in line)
    return (int(fields["Maximum resident set size (kbytes)"]),
            seconds(fields["Elapsed (wall clock) time (h:mm:ss or m:ss)"]),
            float(fields["User time (seconds)"]) + float(fields["System time (seconds)"]))


def measure_size(mgtcal, trials, args, scratch):
    """args.repeats runs of `trials` trials, each run's figures in a list."""
    peaks, walls, cpus = zip(*(measure(mgtcal, trials, args.threads, scratch) for _ in range(args.repeats)))
    return {"trials": trials, "peak_rss_kB": list(peaks), "wall_s": list(walls), "cpu_s": list(cpus)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build"), help="default: build")
    parser.add_argument("--trials-small", type=int, default=1000)
    parser.add_argument("--trials-large", type=int, default=10000)
    parser.add_argument("--threads", type=int, default=0, help="mgtcal run --threads; default 0, every core")
    parser.add_argument("--repeats", type=int, default=1, help="runs of each size; default 1")
    args = parser.parse_args()
    mgtcal = os.path.join(os.path.abspath(args.build_dir), "app", "mgtcal")
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    before = loadavg()
    with tempfile.TemporaryDirectory() as scratch:
        runs = [measure_size(mgtcal, trials, args, scratch) for trials in (args.trials_small, args.trials_large)]
    out = os.path.join(ROOT, "results", "bench")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "rss.json"), "w") as f:
        json.dump({"scenario": SCENARIO, "threads": args.threads, "nproc": os.cpu_count(), "commit": commit or "unknown",
                   "loadavg_before": before, "loadavg_after": loadavg(), "runs": runs,
                   "peak_rss_ratio": statistics.median(runs[1]["peak_rss_kB"]) /
                   statistics.median(runs[0]["peak_rss_kB"])}, f, indent=2)
    print("wrote %s" % os.path.join(out, "rss.json"))


if __name__ == "__main__":
    main()
