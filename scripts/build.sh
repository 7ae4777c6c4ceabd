#!/usr/bin/env bash
# Configures and builds mgtcal (Release) in ./build, or in $MGTCAL_BUILD_DIR if set.
# Usage: scripts/build.sh [cmake args...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${MGTCAL_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
