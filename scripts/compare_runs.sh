#!/usr/bin/env bash
# Exit 0 if two mgtcal output folders hold the same results byte for byte: summary.csv,
# failures.csv, trials.csv (if any), run.json and every point's .summary, .failures and .trials
# CSV; the timing files (timing.csv, manifest.json, the points' .json and .timing.csv) aside.
# Usage: scripts/compare_runs.sh DIR_A DIR_B
set -euo pipefail
a=${1:?usage: compare_runs.sh DIR_A DIR_B}
b=${2:?usage: compare_runs.sh DIR_A DIR_B}
status=0
for d in "$a" "$b"; do
  [[ -f $d/manifest.json ]] || { echo "compare_runs: $d is not a finished run (no manifest.json)" >&2; exit 1; }
done
for f in summary.csv failures.csv run.json trials.csv; do
  [[ -f $a/$f || -f $b/$f ]] || continue
  cmp -s "$a/$f" "$b/$f" || { echo "compare_runs: $f differs" >&2; status=1; }
done
list() { (cd "$1/points" && ls | grep -E '\.(summary|failures|trials)\.csv$' || true); }
if [[ $(list "$a") != "$(list "$b")" ]]; then
  echo "compare_runs: the points/ folders hold different files" >&2
  status=1
else
  for f in $(list "$a"); do
    cmp -s "$a/points/$f" "$b/points/$f" || { echo "compare_runs: points/$f differs" >&2; status=1; }
  done
fi
exit $status
