#!/usr/bin/env bash
# Trial shards merge into one run, byte for byte, for every scenario in scenarios/: each is run
# once on this machine (sweeps as sweeps) with fewer trials, then as n shards of units for each
# n in SHARDS, merged with `mgtcal merge`, and compared (scripts/compare_runs.sh).
# Usage: scripts/check_shards.sh [BUILD_DIR]
# Environment: TRIALS (default 12), UNIT_TRIALS (default 5), SHARDS (default "1 2 3 8 64"),
# SCENARIOS (default every scenarios/*.yaml).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-${MGTCAL_BUILD_DIR:-$root/build}}
mgtcal=$build/app/mgtcal
trials=${TRIALS:-12}
unit=${UNIT_TRIALS:-5}
shard_counts=${SHARDS:-1 2 3 8 64}
work=$(mktemp -d /tmp/mgtcal_shards.XXXXXX)
trap 'rm -rf "$work"' EXIT
failures=0
for scenario in ${SCENARIOS:-$root/scenarios/*.yaml}; do
  name=$(basename "$scenario" .yaml)
  command=run
  grep -q '^sweep:' "$scenario" && command=sweep
  "$mgtcal" "$command" "$scenario" --trials "$trials" --out "$work/$name.local" --quiet >/dev/null
  points=$(ls "$work/$name.local/points" | grep -c '\.json$')
  for n in $shard_counts; do
    dirs=()
    for ((i = 0; i < n; i++)); do
      dirs+=("$work/$name.$n.$i")
      shard=()
      ((n > 1)) && shard=(--shard "$i/$n")
      "$mgtcal" "$command" "$scenario" --trials "$trials" --unit-trials "$unit" "${shard[@]}" --out "${dirs[-1]}" \
        --quiet --threads 1 >/dev/null
    done
    "$mgtcal" merge "${dirs[@]}" --out "$work/$name.$n.merged" >/dev/null
    if "$root/scripts/compare_runs.sh" "$work/$name.$n.merged" "$work/$name.local"; then
      echo "same bytes: $name ($command, $points point(s) x $trials trials, $(( points * ((trials + unit - 1) / unit) )) units) in $n shard(s)"
    else
      echo "DIFFERENT: $name in $n shard(s)"
      failures=$((failures + 1))
    fi
    rm -rf "${dirs[@]}" "$work/$name.$n.merged"
  done
done
((failures == 0)) && echo "check_shards.sh: every scenario, every shard count: same bytes"
exit $((failures > 0))
