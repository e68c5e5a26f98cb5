#!/usr/bin/env bash
# Sets up, builds and runs the default test suite (unit + integration; the
# long physics validations, label "slow", and the stability stress tests,
# label "stress", are left out: `ctest -L slow`, `ctest -L stress`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
cd build
ctest --output-on-failure -j "$(nproc)" -LE 'slow|stress' "$@"
