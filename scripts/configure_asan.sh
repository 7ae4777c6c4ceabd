#!/usr/bin/env bash
# Configures one ASan+UBSan build of mgtcal with clang in BUILD_DIR (default build-fuzz/), shared
# by scripts/fuzz.sh (its libFuzzer harnesses) and scripts/test_sanitized.sh asan (the whole
# test suite), so that the libraries are compiled once for both. Every object carries libFuzzer's
# coverage instrumentation (-fsanitize=fuzzer-no-link), which changes nothing but speed; only the
# fuzz_<name> programs link libFuzzer itself. No benchmarks. The Python module is built, as in
# every build (it makes the libraries position-independent), but test_sanitized.sh does not
# run its tests: /usr/bin/python3 cannot load a sanitizer runtime that is not preloaded.
# Usage: scripts/configure_asan.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-fuzz}
# Packages beyond setup.sh's own list: the CI test command does not need them.
"$root/scripts/setup.sh" clang-14 libclang-rt-14-dev
sanitizers="address,undefined"
# No link-time optimisation: pybind11 would give the Python module clang's -flto, and the LTO link
# then drops the sections of the coverage counters that -fsanitize=fuzzer-no-link adds ("defined in
# discarded section", seen on a fresh build-fuzz/). Defining CMAKE_INTERPROCEDURAL_OPTIMIZATION is
# how pybind11_add_module is told to leave LTO alone.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="-g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,$sanitizers -fno-sanitize-recover=undefined" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=$sanitizers" -DMGTCAL_FUZZ=ON -DMGTCAL_BUILD_BENCH=OFF -DMGTCAL_MIMALLOC=OFF \
  -DCMAKE_INTERPROCEDURAL_OPTIMIZATION=OFF >/dev/null
