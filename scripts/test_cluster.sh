#!/usr/bin/env bash
# The Slurm recipe, run for real: starts a one-node Slurm cluster on localhost
# (scripts/slurm/local_cluster.sh: munged, slurmctld and slurmd in the foreground, no systemd),
# submits job arrays of shards with the dependent merge (scripts/slurm/submit.sh), waits, and
# compares each merged folder with a run of the same scenario on this machine, byte for byte
# (scripts/compare_runs.sh). Not part of CTest or CI: it needs root and the daemons.
#
# Usage: scripts/test_cluster.sh [BUILD_DIR]   (as root, after scripts/setup.sh and a build)
# Cases: the paper's scenario as one point of 2000 trials in 20 units over 8 shards; a sweep
# (sweep_noise, 40 trials per point) over 5 shards; a three-point sweep of 4 trials per point
# over 64 shards (61 of them empty).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-${MGTCAL_BUILD_DIR:-$root/build}}
mgtcal=$build/app/mgtcal
[[ -x $mgtcal ]] || { echo "test_cluster.sh: $mgtcal not built" >&2; exit 2; }
work=$(mktemp -d /tmp/mgtcal_cluster.XXXXXX)
cleanup() {
  "$root/scripts/slurm/local_cluster.sh" stop "$work/cluster" || true
  [[ ${MGTCAL_KEEP:-0} == 1 ]] || rm -rf "$work"
}
trap cleanup EXIT
"$root/scripts/slurm/local_cluster.sh" start "$work/cluster"
# shellcheck disable=SC1091
source "$work/cluster/env"
sinfo

failures=0
check() {  # name shards command scenario [options...]
  local name=$1 shards=$2 command=$3 scenario=$4
  shift 4
  local start end
  start=$(date +%s.%N)
  "$root/scripts/slurm/submit.sh" --wait --shards "$shards" --mgtcal "$mgtcal" "$command" "$scenario" \
    "$work/$name" "$@" || { echo "FAIL $name: the jobs failed; logs:"; tail -n 5 "$work/$name"/logs/*; failures=$((failures + 1)); return; }
  end=$(date +%s.%N)
  "$mgtcal" "$command" "$scenario" --out "$work/$name.local" --quiet "$@" >/dev/null
  if "$root/scripts/compare_runs.sh" "$work/$name/merged" "$work/$name.local"; then
    local units
    units=$(cat "$work/$name"/shard_*/manifest.json | grep -o '"units_run_now": [0-9]*' | awk '{s += $2} END {print s}')
    printf 'PASS %s: %d shards, %d units, merged == local run (Slurm wall %.1f s)\n' "$name" "$shards" "$units" \
      "$(echo "$end - $start" | bc)"
  else
    echo "FAIL $name: merged differs from the local run"
    failures=$((failures + 1))
  fi
}
check paper_one_point 8 run "$root/scenarios/paper.yaml" --trials 2000 --unit-trials 100
check sweep_noise 5 sweep "$root/scenarios/sweep_noise.yaml" --trials 40 --unit-trials 16
check empty_shards 64 sweep "$root/tests/mpi/small.yaml"
# The jobs ran under Slurm: the controller's record of the array's tasks.
grep -c 'JobId=.* done' "$work/cluster/log/slurmctld.log" | xargs echo "slurmctld: jobs done:"
((failures == 0)) && echo "test_cluster.sh: all cases passed" || echo "test_cluster.sh: $failures case(s) failed"
exit $((failures > 0))
