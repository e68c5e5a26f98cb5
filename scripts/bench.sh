#!/usr/bin/env bash
# Speed benchmark (one core): particle-steps per second for dense sheared
# systems, Q = 1, 1.05, 2, 3 and N = 1000, 8000 (I = 1e-2, stress control).
# Pass --quick for N = 1000 only.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build >/dev/null
taskset -c 0 ./build/bench/rodflow_bench "$@"
