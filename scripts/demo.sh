#!/usr/bin/env bash
# Sets up, builds and runs a small built-in example: 500 frictionless
# spheres sheared at I = 10^-1.5 under p_y = 1e-3, then prints the steady
# state mu, phi, Z with error bars (about a minute on one core).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
./build/jobrunner/rodflow run --config config/demo.toml
