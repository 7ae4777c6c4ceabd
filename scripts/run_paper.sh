#!/usr/bin/env bash
# Sets up, builds and runs the main job: the paper's scenario end to end, with every estimator,
# printing a short table of results. Extra arguments go to `mgtcal run` (e.g. --trials 200).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
"$root/build/app/mgtcal" run "$root/scenarios/paper.yaml" --out "$root/out/paper" "$@"
