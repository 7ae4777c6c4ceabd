#!/usr/bin/env bash
# Installs the Debian packages mgtcal needs (as root, idempotent). Nothing else: no daemon is
# enabled or started (scripts/slurm/local_cluster.sh starts Slurm's and munge's by hand).
# chromium: the report's browser test (tests/scripts/test_report_browser.py, CTest report.browser).
# Usage: scripts/setup.sh [PACKAGE...]: also the packages named (a tool's own, such as fuzz.sh's).
set -euo pipefail
packages=("$@"
  build-essential cmake pkg-config clang-format
  libeigen3-dev libceres-dev libnlopt-cxx-dev libgeographiclib-dev
  libbenchmark-dev libgtest-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev librandom123-dev libtbb-dev libmimalloc-dev
  python3 python3-matplotlib
  pybind11-dev python3-dev python3-numpy python3-pytest python3-setuptools python3-pip
  libopenmpi-dev openmpi-bin
  slurm-wlm munge
  chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
