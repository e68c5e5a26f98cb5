#!/usr/bin/env bash
# Installs (idempotently, with apt-get) everything rodflow needs and builds it
# optimised (Release, -O3, no -ffast-math) into build/.
# Usage: scripts/setup.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build}"

PACKAGES=(build-essential cmake ninja-build git pkg-config
          libeigen3-dev libsqlite3-dev sqlite3 libhdf5-dev hdf5-tools
          libspdlog-dev libcli11-dev libgtest-dev nlohmann-json3-dev
          clang-format  # scripts/check_style.sh (scripts/test.sh runs it)
          python3 python3-numpy python3-matplotlib python3-h5py
          python3-ase python3-meshio  # readers of the export-snapshot files (tests)
          slurm-wlm munge  # a real single-node Slurm for tests/integration/slurm.sh
          chromium)  # headless browser for the report test (tests/integration/report.sh)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)"
