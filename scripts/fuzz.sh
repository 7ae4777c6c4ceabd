#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz with clang, ASan and UBSan in build-fuzz/ (or
# $MGTCAL_FUZZ_BUILD_DIR; configured by scripts/configure_asan.sh, the build test_sanitized.sh
# asan also uses) and runs each for SECONDS (default 60) from its seed corpus
# tests/fuzz/corpus/<name>; the inputs it finds go to build-fuzz/corpus/<name>, crashes, leaks,
# timeouts (over 20 s) and running out of memory to build-fuzz/findings/. Prints the executions
# and findings per harness; exits 1 if any. Inputs slower than libFuzzer's 10 s report are saved
# there too (slow-unit-*) and counted apart: a loaded machine makes them (the time is wall time).
# Usage: scripts/fuzz.sh [SECONDS [HARNESS...]]   harnesses: dataset json plain_csv scenario unit
# MGTCAL_FUZZ_RUNS=N runs each harness for N executions instead (no time limit), as the 10^6
# goal of issue 11 asks: MGTCAL_FUZZ_RUNS=1000000 scripts/fuzz.sh 0 scenario.
# MGTCAL_FUZZ_MAX_LEN sets libFuzzer's -max_len (default 8192 bytes).
# The dataset and JSON harnesses need only the core library and unit only the unit decoder;
# plain_csv and scenario build the estimators too (a long clang build on 2 cores the first time).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${MGTCAL_FUZZ_BUILD_DIR:-$root/build-fuzz}
seconds=${1:-60}
runs=${MGTCAL_FUZZ_RUNS:-}
max_len=${MGTCAL_FUZZ_MAX_LEN:-8192}
if [[ -n "$runs" ]]; then limit=(-runs="$runs"); else limit=(-max_total_time="$seconds"); fi
shift || true
harnesses=("$@")
((${#harnesses[@]})) || harnesses=(dataset json plain_csv scenario unit)

"$root/scripts/configure_asan.sh" "$build"
# The harnesses' scratch folders (the dataset and plain CSV readers take paths, so every input is
# written to files first): in memory where /dev/shm is, which makes those harnesses faster.
scratch="$build/tmp"
[[ -d /dev/shm && -w /dev/shm ]] && scratch="/dev/shm/mgtcal_fuzz_$$"
mkdir -p "$build/findings" "$scratch"
status=0
summary=""
for h in "${harnesses[@]}"; do
  nice -n 10 cmake --build "$build" --target "fuzz_$h" -j"$(nproc)"
  mkdir -p "$build/corpus/$h"
  log="$build/fuzz_$h.log"
  TMPDIR="$scratch" nice -n 10 "$build/tests/fuzz_$h" "${limit[@]}" -max_len="$max_len" -timeout=20 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/findings/$h-" \
    "$build/corpus/$h" "$root/tests/fuzz/corpus/$h" >"$log" 2>&1 || status=1
  executed=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  seconds_taken=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' || echo "?")
  findings=$(find "$build/findings" -name "$h-*" ! -name "$h-slow-unit-*" | wc -l)
  slow=$(find "$build/findings" -name "$h-slow-unit-*" | wc -l)
  summary+="$h: $executed executions in ${seconds_taken} s, $findings finding(s), $slow slow unit(s) (log: $log)"$'\n'
done
rm -rf "$scratch"
printf '%s' "$summary"
exit "$status"
