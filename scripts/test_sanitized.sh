#!/usr/bin/env bash
# Builds mgtcal with ASan+UBSan and, separately, with TSan, and in each runs the whole test suite
# and a short run of every shipped scenario (2 trials; a sweep runs every point). Any report
# stops it with a non-zero exit.
#   asan  clang-14 in build-fuzz/, configured by scripts/configure_asan.sh: the build that
#         scripts/fuzz.sh's harnesses use, so the libraries are compiled once for both
#   tsan  g++ in build-tsan/
# Usage: scripts/test_sanitized.sh [asan] [tsan]   (default both; each is a long build on 2 cores)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
modes=("$@")
((${#modes[@]})) || modes=(asan tsan)
"$root/scripts/setup.sh"

for mode in "${modes[@]}"; do
  case "$mode" in
    asan)
      build="$root/build-fuzz"
      "$root/scripts/configure_asan.sh" "$build"
      skip=(-E '^(python|mpi)[.]')  # python: see configure_asan.sh; mpi: below, without leak checks
      export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" ;;
    tsan)
      build="$root/build-tsan"
      skip=()
      # No Python module: /usr/bin/python3 cannot load a sanitizer runtime that is not preloaded.
      cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMGTCAL_BUILD_BENCH=OFF -DMGTCAL_BUILD_PYTHON=OFF -DMGTCAL_MIMALLOC=OFF \
        -DCMAKE_CXX_FLAGS="-g -fsanitize=thread" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" >/dev/null
      export TSAN_OPTIONS="halt_on_error=1:suppressions=$root/scripts/tsan_suppressions.txt" ;;
    *) echo "unknown mode '$mode' (asan or tsan)" >&2; exit 2 ;;
  esac
  nice -n 10 cmake --build "$build" -j"$(nproc)"
  ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "${skip[@]}"
  if [[ $mode == asan ]]; then
    # Open MPI does not free what it allocates for itself (its components, loaded with dlopen and
    # unloaded at MPI_Finalize, so a suppression cannot name them): LeakSanitizer reports some
    # 120 kB in 3300 allocations, every one in Open MPI's code. The mpirun tests therefore run
    # with ASan and UBSan but without the leak check; mgtcal's own code in them is the runner's,
    # which the tests above check for leaks without MPI.
    ASAN_OPTIONS="abort_on_error=1:detect_leaks=0" ctest --test-dir "$build" --output-on-failure -R '^mpi[.]'
  fi
  for scenario in "$root"/scenarios/*.yaml; do
    name=$(basename "$scenario" .yaml)
    command=run
    grep -q '^sweep:' "$scenario" && command=sweep
    echo "== $mode: mgtcal $command $name"
    "$build/app/mgtcal" "$command" "$scenario" --trials 2 --quiet --force --out "$build/scenario_runs/$name" >/dev/null
  done
  echo "$mode: clean"
done
