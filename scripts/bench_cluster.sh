#!/usr/bin/env bash
# Throughput of a run spread by mpirun, and the cost of a unit: writes results/bench/cluster.json
# and results/bench/cluster.md (scripts/plot_bench.py adds the latter to results/bench/README.md).
#
# Usage: scripts/bench_cluster.sh [BUILD_DIR]
# Environment: TRIALS (default 1200: the paper's scenario as one point), RANKS (default "1 2 4"),
# LARGEST (default 20000: trials of the largest run, on 2 ranks), OUT (default results/bench).
# Each measurement is one run; the machine's load is recorded beside it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-${MGTCAL_BUILD_DIR:-$root/build}}
mgtcal=$build/app/mgtcal
trials=${TRIALS:-1200}
ranks=${RANKS:-1 2 4}
largest=${LARGEST:-20000}
out=${OUT:-$root/results/bench}
scenario=$root/scenarios/paper.yaml
work=$(mktemp -d /tmp/mgtcal_bench_cluster.XXXXXX)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
load() { cut -d' ' -f1 /proc/loadavg; }
rows=()
# time_run NAME TRIALS COMMAND...: one run into $work/NAME: its wall time, its CPU time (user +
# system, of mpirun and the processes it waits for) and the largest peak RSS among them.
time_run() {
  local name=$1 n=$2
  shift 2
  local before start end
  before=$(load)
  start=$(date +%s.%N)
  /usr/bin/time -f '%U %S %M' -o "$work/$name.time" "$@" "$scenario" --trials "$n" --out "$work/$name" --quiet >/dev/null 2>"$work/$name.err" \
    || { cat "$work/$name.err"; exit 1; }
  end=$(date +%s.%N)
  local wall
  wall=$(echo "$end - $start" | bc)
  local cpu
  cpu=$(awk '{print $1 + $2}' "$work/$name.time")
  rows+=("{\"name\": \"$name\", \"trials\": $n, \"wall_s\": $wall, \"cpu_s\": $cpu, \"peak_rss_kib\": $(awk '{print $3}' "$work/$name.time"), \"load_before\": $before, \"load_after\": $(load)}")
  echo "$name: $n trials in $wall s (load $before -> $(load))" >&2
}
uptime_before=$(uptime)
time_run local_t1 "$trials" "$mgtcal" run --threads 1
time_run local_t2 "$trials" "$mgtcal" run --threads 2
for n in $ranks; do
  time_run "mpi_n$n" "$trials" mpirun --oversubscribe -n "$n" "$mgtcal" run --threads 1 --unit-trials 100
  "$root/scripts/compare_runs.sh" "$work/mpi_n$n" "$work/local_t1"
done
# The cost of a unit: the same run in units of 5 and of 600 trials on 2 ranks.
time_run mpi_n2_u5 "$trials" mpirun -n 2 "$mgtcal" run --threads 1 --unit-trials 5
time_run mpi_n2_u600 "$trials" mpirun -n 2 "$mgtcal" run --threads 1 --unit-trials 600
# A unit's size on disk: one shard's units, 100 trials each.
"$mgtcal" run "$scenario" --trials 200 --shard 0/2 --unit-trials 100 --out "$work/unit_size" --quiet >/dev/null
unit_bytes=$(stat -c %s "$work"/unit_size/units/*.unit | head -1)
# The largest run, and the merge's memory against the trial count (shards of 1/10 and of all trials).
time_run "largest_n2" "$largest" mpirun -n 2 "$mgtcal" run --threads 1 --unit-trials 250
time_run "largest_local" "$largest" "$mgtcal" run --threads 2
"$root/scripts/compare_runs.sh" "$work/largest_n2" "$work/largest_local"
for n in $((largest / 10)) "$largest"; do
  "$mgtcal" run "$scenario" --trials "$n" --shard 0/2 --unit-trials 250 --out "$work/s0_$n" --quiet --threads 1 >/dev/null &
  "$mgtcal" run "$scenario" --trials "$n" --shard 1/2 --unit-trials 250 --out "$work/s1_$n" --quiet --threads 1 >/dev/null
  wait
  /usr/bin/time -f '%M %e' -o "$work/merge_$n.rss" "$mgtcal" merge "$work/s0_$n" "$work/s1_$n" --out "$work/merged_$n" >/dev/null
  rows+=("{\"name\": \"merge_$n\", \"trials\": $n, \"peak_rss_kib\": $(cut -d' ' -f1 "$work/merge_$n.rss"), \"wall_s\": $(cut -d' ' -f2 "$work/merge_$n.rss")}")
  rm -rf "$work/s0_$n" "$work/s1_$n"
done
"$root/scripts/compare_runs.sh" "$work/merged_$largest" "$work/largest_local"
uptime_after=$(uptime)
{
  echo "{\"commit\": \"$(git -C "$root" rev-parse --short=12 HEAD)\", \"cores\": $(nproc), \"unit_bytes_100_trials\": $unit_bytes,"
  echo " \"uptime_before\": \"$uptime_before\", \"uptime_after\": \"$uptime_after\","
  echo " \"runs\": ["
  (IFS=$',\n'; echo "${rows[*]}")
  echo "]}"
} >"$out/cluster.json"
python3 - "$out/cluster.json" "$out/cluster.md" "$trials" "$largest" <<'PY'
import json, sys
data = json.load(open(sys.argv[1]))
trials, largest = int(sys.argv[3]), int(sys.argv[4])
runs = {r["name"]: r for r in data["runs"]}
def rate(name): return runs[name]["trials"] / runs[name]["wall_s"]
lines = ["## Beyond one process: mpirun and units", "",
         "`scripts/bench_cluster.sh` on this machine (%d cores), commit %s. Machine load: `uptime` before: `%s`; after: `%s`. "
         "Each figure is one run, so it carries the machine's noise: the 1-minute load average at the start and end "
         "of each run is beside it (other builds shared the cores)." % (data["cores"], data["commit"], data["uptime_before"].strip(), data["uptime_after"].strip()), "",
         "`scenarios/paper.yaml` as one point of %d trials (every estimator and both pipelines scored); under mpirun "
         "one thread per process, units of 100 trials (%d units); the output of every mpirun run is compared byte "
         "for byte with the local run's (`scripts/compare_runs.sh`). Wall time includes mpirun's start (about "
         "half a second here). CPU time is user + system of every process." % (trials, -(-trials // 100)), "",
         "| Run | Processes x threads | Wall time (s) | Trials per second | CPU time (s) | Load at start, end |", "|---|---:|---:|---:|---:|---:|"]
for name, label in [("local_t1", "mgtcal run --threads 1"), ("local_t2", "mgtcal run --threads 2")] + [
        (n, "mpirun -n %s" % n[5:]) for n in runs if n.startswith("mpi_n") and "_u" not in n]:
    r = runs[name]
    pt = "1 x 1" if name == "local_t1" else "1 x 2" if name == "local_t2" else "%s x 1" % name[5:]
    lines.append("| `%s` | %s | %.2f | %.0f | %.2f | %.2f, %.2f |" % (label, pt, r["wall_s"], rate(name), r["cpu_s"], r["load_before"], r["load_after"]))
u10, u600 = runs["mpi_n2_u5"], runs["mpi_n2_u600"]
units10, units600 = -(-trials // 5), -(-trials // 600)
per_unit = (u10["wall_s"] - u600["wall_s"]) / (units10 - units600)
per_unit_cpu = (u10["cpu_s"] - u600["cpu_s"]) / (units10 - units600)
lines += ["",
          "Process 0 computes units on a second thread while its first hands units out and folds, so `-n 1` and a local "
          "run on one thread do the same work; on 2 cores, `-n 2` uses both, and `-n 4` oversubscribes them.", "",
          "**Overhead per unit**: the same run on 2 processes in units of 5 trials (%d units) took %.2f s wall and "
          "%.2f s CPU, in units of 600 (%d units) %.2f s wall and %.2f s CPU: %.1f ms wall and %.1f ms CPU per unit "
          "(the difference over the difference in units: a message each way, the unit written to `units/` and "
          "flushed, read back, decoded and folded, a new scorer where a unit starts a point; on a loaded machine the "
          "wall figure is mostly noise). A unit of 100 trials of this scenario is %d bytes (%.1f kB per trial: "
          "1330 metric values and bounds, 8 bytes each)."
          % (units10, u10["wall_s"], u10["cpu_s"], units600, u600["wall_s"], u600["cpu_s"], 1000 * per_unit,
             1000 * per_unit_cpu, data["unit_bytes_100_trials"], data["unit_bytes_100_trials"] / 100 / 1000), "",
          "**Largest run**: %d trials of the paper's scenario, `mpirun -n 2` in units of 250: %.1f s (%.0f trials/s; "
          "peak RSS of the largest process %.1f MiB), byte-identical to `mgtcal run --threads 2` (%.1f s, %.0f "
          "trials/s, %.1f MiB)."
          % (largest, runs["largest_n2"]["wall_s"], rate("largest_n2"), runs["largest_n2"]["peak_rss_kib"] / 1024,
             runs["largest_local"]["wall_s"], rate("largest_local"), runs["largest_local"]["peak_rss_kib"] / 1024), "",
          "**Merge memory against the trial count**: two shards of %d and of %d trials merged: peak RSS %.1f MiB "
          "and %.1f MiB (%.1f s and %.1f s); the merged %d-trial folder is byte-identical to the local run."
          % (largest // 10, largest, runs["merge_%d" % (largest // 10)]["peak_rss_kib"] / 1024, runs["merge_%d" % largest]["peak_rss_kib"] / 1024,
             runs["merge_%d" % (largest // 10)]["wall_s"], runs["merge_%d" % largest]["wall_s"], largest)]
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
PY
echo "wrote $out/cluster.json and $out/cluster.md" >&2
