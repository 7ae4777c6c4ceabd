#!/usr/bin/env bash
# Regenerates results/: runs every shipped scenario (scenarios/*.yaml) into results/<name>/,
# draws the figures and reports (scripts/plot_results.py) and writes results/README.md
# (scripts/results_readme.py). Build first (scripts/build.sh).
# Usage: scripts/make_results.sh [--threads N]
# Environment: MGTCAL (the program, default build/app/mgtcal), PYTHON (with matplotlib,
# default /usr/bin/python3).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mgtcal=${MGTCAL:-$root/build/app/mgtcal}
python=${PYTHON:-/usr/bin/python3}
threads=0
if [[ ${1:-} == --threads ]]; then threads=$2; fi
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

"$mgtcal" validate scenarios/*.yaml
names=()
for file in scenarios/*.yaml; do
  name=$(basename "$file" .yaml)
  names+=("$name")
  echo "== $name"
  rm -rf "${results:?}/$name"
  if grep -q '^sweep:' "$file"; then
    "$mgtcal" sweep "$file" --out "$results/$name" --threads "$threads" --quiet
  else
    "$mgtcal" run "$file" --out "$results/$name" --threads "$threads" --quiet
  fi
done

# The paper run again with one row per trial, for the distribution figure only: the same seed
# gives the same trials bit for bit; trials.csv is too large to commit, so it stays in scratch.
"$mgtcal" run scenarios/paper.yaml --out "$scratch/paper" --threads "$threads" --per-trial --quiet > /dev/null
"$python" "$root/scripts/plot_results.py" --trials-csv "$scratch/paper/trials.csv" "$results/paper"
for name in "${names[@]}"; do
  [[ $name == paper ]] && continue
  "$python" "$root/scripts/plot_results.py" "$results/$name"
done
"$python" "$root/scripts/results_readme.py" "$results"
