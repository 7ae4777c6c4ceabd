#!/usr/bin/env bash
# Formats every tracked C++ file with the project's .clang-format, or (--check) lists the files
# that differ from it and exits 1: CTest's format.check runs the check.
# Usage: scripts/format.sh [--check]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
clang_format=${CLANG_FORMAT:-clang-format}
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
if [[ "${1:-}" == "--check" ]]; then
  status=0
  for f in "${files[@]}"; do
    if ! "$clang_format" --dry-run -Werror "$f" 2>/dev/null; then
      echo "not formatted: $f (scripts/format.sh formats it)"
      status=1
    fi
  done
  ((status == 0)) && echo "${#files[@]} files formatted as .clang-format says"
  exit "$status"
fi
"$clang_format" -i "${files[@]}"
