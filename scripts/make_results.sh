#!/usr/bin/env bash
# Regenerates results/: runs every shipped scenario (scenarios/*.yaml but the template) into
# results/<name>/ and writes each one's report with `mgtcal report` (report.md and figures/;
# `mgtcal report results/<name> --html` gives the self-contained page, not committed), then
# results/README.md (scripts/results_readme.py). Each scenario runs a second time with
# --per-trial into a scratch folder (the same seed gives the same trials bit for bit) for the
# report's bootstrap intervals and paired comparisons: trials.csv is too large to commit.
# --report-only: run nothing, write the reports of the folders already in results/ (their
# intervals then chi-squared, from summary.csv). Build first (scripts/build.sh).
# Usage: scripts/make_results.sh [--threads N] [--report-only] [NAME...]   (NAME: only these scenarios)
# Environment: MGTCAL (the program, default build/app/mgtcal), PYTHON (with matplotlib,
# default /usr/bin/python3).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mgtcal=${MGTCAL:-$root/build/app/mgtcal}
python=${PYTHON:-/usr/bin/python3}
threads=0
report_only=false
if [[ ${1:-} == --threads ]]; then threads=$2; shift 2; fi
if [[ ${1:-} == --report-only ]]; then report_only=true; shift; fi
if [[ ! -x $mgtcal ]]; then
  echo "make_results.sh: $mgtcal not found; run scripts/build.sh first" >&2
  exit 2
fi
# Relative paths from the repository's root, so that the manifests and reports name
# scenarios/<name>.yaml wherever the repository is checked out.
cd "$root"
mgtcal=$(realpath "$mgtcal")
results=results
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

names=("$@")
if ((${#names[@]} == 0)); then
  for file in scenarios/*.yaml; do
    name=$(basename "$file" .yaml)
    [[ $name == template ]] || names+=("$name")
  done
fi
for name in "${names[@]}"; do "$mgtcal" validate "scenarios/$name.yaml" > /dev/null; done
for name in "${names[@]}"; do
  file=scenarios/$name.yaml
  command=run
  grep -q '^sweep:' "$file" && command=sweep
  echo "== $name"
  trials=()
  if ! $report_only; then
    rm -rf "${results:?}/$name"
    "$mgtcal" "$command" "$file" --out "$results/$name" --threads "$threads" --quiet > /dev/null
    "$mgtcal" "$command" "$file" --out "$scratch/$name" --threads "$threads" --quiet --per-trial > /dev/null
    trials=(--trials-csv "$scratch/$name/trials.csv")
  fi
  rm -rf "${results:?}/$name/figures"  # none left from an earlier layout of the figures
  MGTCAL_PYTHON=$python "$mgtcal" report "$results/$name" "${trials[@]}"
  rm -rf "${scratch:?}/$name"
done
"$python" "$root/scripts/results_readme.py" "$results"
