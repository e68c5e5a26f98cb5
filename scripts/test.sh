#!/usr/bin/env bash
# Sets up, builds and runs the default test suite (unit + integration; the
# long physics validations, label "slow", are left out: `ctest -L slow`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
cd build
ctest --output-on-failure -j "$(nproc)" -LE slow "$@"
