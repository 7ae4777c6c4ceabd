#!/usr/bin/env bash
# Builds mgtcal (Release, through scripts/build.sh) and runs its benchmarks. Writes results/bench/:
#   benchmarks.json     Google Benchmark's JSON output of mgtcal_bench
#   accuracy.json       every solver on the shared objectives, N seeded problems (mgtcal_solver_accuracy)
#   machine.json        cores, CPU, compiler, build type, commit, date, and the load average
#                       before, during (sampled every 5 s) and after the measurements
#   rss.json            with --rss: peak memory of 1,000 and 10,000 paper trials (scripts/measure_rss.py)
#   README.md, time_vs_poses.png   tables and the scaling plot (scripts/plot_bench.py)
# The machine is measured as it is: if others are using it, the load average says so.
#
# Usage: scripts/run_bench.sh [--build-dir DIR] [--min-time SECONDS] [--repetitions N]
#                             [--problems N] [--filter REGEX] [--rss]
#   --build-dir    default build (relative to the repository), as scripts/build.sh
#   --min-time     Google Benchmark's --benchmark_min_time per benchmark; default 0.05
#   --repetitions  runs of each benchmark, the tables use the median; default 3
#   --problems     seeded problems per objective for the accuracy table; default 50
#   --filter       Google Benchmark's --benchmark_filter; default all
#   --rss          also measure peak memory against the trial count, one run of each size (3 to 4
#                  minutes more; scripts/measure_rss.py --repeats N for a steadier figure)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
min_time=0.05
repetitions=3
problems=50
filter=.
rss=false
while [[ $# -gt 0 ]]; do
  case $1 in
    --build-dir) build=$(realpath -m "$2"); shift 2 ;;
    --min-time) min_time=$2; shift 2 ;;
    --repetitions) repetitions=$2; shift 2 ;;
    --problems) problems=$2; shift 2 ;;
    --filter) filter=$2; shift 2 ;;
    --rss) rss=true; shift ;;
    *) echo "run_bench.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
out=$root/results/bench
mkdir -p "$out"

MGTCAL_BUILD_DIR=$build "$root/scripts/build.sh"

load_log=$(mktemp)
(while true; do cat /proc/loadavg; sleep 5; done) >"$load_log" &
sampler=$!
trap 'kill "$sampler" 2>/dev/null || true; rm -f "$load_log"' EXIT

# Before the run: its own outputs under results/bench/ would count as modifications after it.
dirty=$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | wc -l)
load_before=$(cat /proc/loadavg)
compilers_before=$(pgrep -c -x cc1plus || true)
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
# Random interleaving runs the repetitions of all benchmarks in a random order, so that a slow
# spell of the machine spreads over all of them instead of biasing one against another.
"$build/bench/mgtcal_bench" --benchmark_min_time="$min_time" --benchmark_repetitions="$repetitions" \
  --benchmark_enable_random_interleaving=true \
  --benchmark_filter="$filter" --benchmark_out="$out/benchmarks.json" --benchmark_out_format=json
# Google Benchmark indents its JSON; without the indentation the committed file stays under 2 MB.
python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); json.dump(d, open(sys.argv[1], "w"), separators=(",", ":"))' \
  "$out/benchmarks.json"
"$build/bench/mgtcal_solver_accuracy" --problems "$problems" --out "$out/accuracy.json"
finished=$(date -u +%Y-%m-%dT%H:%M:%SZ)
load_after=$(cat /proc/loadavg)
compilers_after=$(pgrep -c -x cc1plus || true)
kill "$sampler"
if $rss; then "$root/scripts/measure_rss.py" --build-dir "$build"; fi

compiler=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")
commit=$(git -C "$root" rev-parse HEAD 2>/dev/null || echo unknown)
python3 - "$out/machine.json" "$load_log" <<EOF
import json, os, sys
samples = [float(line.split()[0]) for line in open(sys.argv[2]) if line.strip()]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
autogroup = "/proc/sys/kernel/sched_autogroup_enabled"
json.dump({
    "nproc": int("$(nproc)"),
    "cpu_model": cpu,
    "kernel": "$(uname -sr)",
    "compiler": "$compiler",
    "compiler_version": """$("$compiler" --version | head -n 1)""",
    "cmake_build_type": "$build_type",
    "build_dir": "$build",
    "commit": "$commit",
    "modified_tracked_files": int("$dirty"),
    "started_utc": "$started",
    "finished_utc": "$finished",
    "min_time_s": float("$min_time"),
    "repetitions": int("$repetitions"),
    "accuracy_problems": int("$problems"),
    "loadavg_before": "$load_before",
    "loadavg_after": "$load_after",
    "load1_during": {"samples": len(samples), "min": min(samples), "max": max(samples),
                     "mean": sum(samples) / len(samples)},
    "compilers_running_before": int("${compilers_before:-0}"),
    "compilers_running_after": int("${compilers_after:-0}"),
    "sched_autogroup_enabled": open(autogroup).read().strip() == "1" if os.path.exists(autogroup) else None,
}, open(sys.argv[1], "w"), indent=2)
EOF

"$root/scripts/plot_bench.py" "$out"
echo "wrote $out"
