#!/usr/bin/env bash
# Sets up, builds and runs the main job: the paper's scenario end to end, with every estimator,
# printing a short table of results, then its report (out/paper/report.md and report.html, with the
# paper's tables side by side). Extra arguments go to `mgtcal run` (e.g. --trials 200).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
# out/paper is this script's own folder: a second run replaces the first one (--force), unless
# the arguments ask to resume it or say --force themselves.
replace=(--force)
for argument in "$@"; do
  [[ $argument == --resume || $argument == --force ]] && replace=()
done
"$root/build/app/mgtcal" run "$root/scenarios/paper.yaml" --out "$root/out/paper" --per-trial "${replace[@]}" "$@"
"$root/build/app/mgtcal" report "$root/out/paper" --html
