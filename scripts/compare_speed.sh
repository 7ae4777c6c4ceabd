#!/usr/bin/env bash
# Compares the speed of mgtcal at a reference commit with this working tree, side by side in one
# run on one machine. Builds both (Release, tests and benchmarks off, target mgtcal only):
#   REF           exported with git archive into $dir/ref-<sha>/src, built in $dir/ref-<sha>/build
#   working tree  this checkout as it is (uncommitted changes included), built in $dir/work-<id>
#                 (<id> a checksum of the checkout's path), not in build/
# where $dir is $MGTCAL_COMPARE_DIR, default /tmp/mgtcal_compare. The folders stay, so a second
# run only rebuilds what changed (delete them to start afresh). Then scripts/speed_side_by_side.py
# runs both programs on the same workloads, interleaved, and writes speed_comparison.md and
# speed_comparison.json: each one's median CPU ms per trial, the ratio, the 1-trial (start-up)
# runs and the machine's load (see that script for how the CPU time is measured and reported).
#
# Usage: scripts/compare_speed.sh REF [--jobs N] [--workload FILE]... [--trials N]
#                                     [--repetitions R] [--out DIR]
#   REF            a git commit-ish of this repository (e.g. 5a72aac)
#   --jobs         parallel compile jobs; default 2
#   --workload     scenario file run by both programs, repeatable; default
#                  bench/workloads/reference.yaml (the reference workload) and scenarios/paper.yaml
#   --trials       trials per timed run of every workload; default 1000 for the reference workload and
#                  for --workload files, 300 for scenarios/paper.yaml (5 to 7 s of CPU a run at 5a72aac)
#   --repetitions  timed runs per program and workload; default 7
#   --out          output folder; default results/bench
# Run it under `nice` on a shared machine; it exits non-zero if a build or a run fails.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ $# -eq 0 ]]; then
  echo "compare_speed.sh: REF is required (see --help)" >&2
  exit 2
elif [[ $1 == -h || $1 == --help ]]; then
  sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"
  exit 0
fi
ref=$1
shift
jobs=2
forwarded=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --jobs) jobs=$2; shift 2 ;;
    --workload | --trials | --repetitions | --out) forwarded+=("$1" "$2"); shift 2 ;;
    *) echo "compare_speed.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
dir=${MGTCAL_COMPARE_DIR:-/tmp/mgtcal_compare}

ref_sha=$(git -C "$root" rev-parse --verify --quiet "$ref^{commit}") ||
  { echo "compare_speed.sh: $ref is not a commit of $root" >&2; exit 2; }
work_head=$(git -C "$root" rev-parse HEAD)
# Before the run: its own outputs under results/bench/ would count as modifications after it.
work_modified=$(git -C "$root" status --porcelain --untracked-files=no | wc -l)
work_untracked=$(git -C "$root" ls-files --others --exclude-standard | wc -l)
ref_src=$dir/ref-$ref_sha/src
ref_build=$dir/ref-$ref_sha/build
work_build=$dir/work-$(printf '%s' "$root" | cksum | cut -d' ' -f1)

build() {  # build SOURCE BUILD_DIR: configure and build the mgtcal target, the log in BUILD_DIR/build.log
  mkdir -p "$2"
  echo "building $1 in $2" >&2
  if ! { cmake -S "$1" -B "$2" -DCMAKE_BUILD_TYPE=Release -DMGTCAL_BUILD_TESTS=OFF -DMGTCAL_BUILD_BENCH=OFF &&
         cmake --build "$2" --target mgtcal -j"$jobs"; } >"$2/build.log" 2>&1; then
    tail -n 30 "$2/build.log" >&2
    echo "compare_speed.sh: building $1 failed; the whole log is $2/build.log" >&2
    exit 1
  fi
}

if [[ ! -f $ref_src/CMakeLists.txt ]]; then
  # Exported into a scratch folder first, so that an interrupted export is not taken for a whole one.
  rm -rf "$ref_src.partial"
  mkdir -p "$ref_src.partial"
  git -C "$root" archive "$ref_sha" | tar -x -C "$ref_src.partial"
  mv "$ref_src.partial" "$ref_src"
fi
build "$ref_src" "$ref_build"
build "$root" "$work_build"

work_label="working tree at $work_head, $work_modified modified tracked file(s), $work_untracked untracked"
/usr/bin/python3 "$root/scripts/speed_side_by_side.py" \
  --ref "$ref_build/app/mgtcal" --ref-label "$ref ($ref_sha)" \
  --new "$work_build/app/mgtcal" --new-label "$work_label" "${forwarded[@]}"
