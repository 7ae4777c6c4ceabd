#!/usr/bin/env bash
# Installs the Debian packages mgtcal needs (as root, idempotent). Nothing else.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev libnlopt-cxx-dev libgeographiclib-dev
  libbenchmark-dev libgtest-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev librandom123-dev libtbb-dev
  python3 python3-matplotlib python3-numpy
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
