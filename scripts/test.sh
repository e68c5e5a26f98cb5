#!/usr/bin/env bash
# Sets up, builds and runs the default test suite (unit + integration; the
# long physics validations, label "slow", the stability stress tests, label
# "stress", and clang-tidy, label "lint" (scripts/check_tidy.sh), are left
# out: `ctest -L slow`, `ctest -L stress`, `ctest -L lint`), after the style
# check of the C++ sources (scripts/check_style.sh) and the check that every
# path a file cites exists (scripts/check_cites.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
scripts/check_style.sh
scripts/check_cites.sh
cd build
ctest --output-on-failure -j "$(nproc)" -LE 'slow|stress|lint' "$@"
