#!/usr/bin/env bash
# A reduced version of the paper's study that runs in well under an hour on
# 2 cores: Q in {1, 1.02, 1.05, 1.1, 1.5, 2, 3}, N = 400, five inertial
# numbers at the high end of the paper's range (I = 10^-2 ... 10^-1),
# warm-start chains from the highest I down (fresh packing: strain 10 before
# averaging; warm starts: 4), averages over strain 5, one seed.
# Then aggregate (fits over 10^-2 <= I <= 10^-1) and plot into docs/.
# Usage: scripts/campaign.sh [OUTDIR]   (default campaign/)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build >/dev/null
R=./build/jobrunner/rodflow
OUT="${1:-campaign}"
mkdir -p "$OUT"
DB="$OUT/campaign.db"
$R submit --db "$DB" --q 1,1.02,1.05,1.1,1.5,2,3 --log10-inertial=-1,-1.25,-1.5,-1.75,-2 \
  --seeds 1 --particles 400 --strain-equilibrate 10 --strain-average 5 --warm-start \
  --strain-equilibrate-warm 4
$R worker --db "$DB" --workdir "$OUT/work" --until-empty --quiet &
$R worker --db "$DB" --workdir "$OUT/work" --until-empty --quiet &
wait
$R status --db "$DB"
$R results --db "$DB"
$R aggregate --db "$DB" --i-min 0.01 --i-max 0.1 | tee "$OUT/curves.txt"
mkdir -p docs/figures
$R plot --db "$DB" --out docs/figures --workdir "$OUT/work" --force
