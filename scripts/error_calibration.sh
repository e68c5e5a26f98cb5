#!/usr/bin/env bash
# Are the reported error bars right? 8 seeds of the same point for
# Q = 1, 1.05, 2, 3 (N = 250, I = 10^-2, strains 5 + 5), and for the rods
# also after a long equilibration (Q = 2: 15 + 5, Q = 3: 20 + 5), through the
# job queue; then the spread of the seeds' means against the rms reported
# error, per quantity (scripts/accuracy.py --seed-table-only; docs/notes/accuracy.md).
# Usage: scripts/error_calibration.sh [OUTDIR] [WORKERS]   (about 1.5 CPU-hours)
#   COMPARE_DB=old.db: print the ratio of the same runs from another binary beside.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-error-calibration}"
WORKERS="${2:-2}"
R="${RODFLOW:-./build/jobrunner/rodflow}"
mkdir -p "$OUT"
DB="$OUT/calib.db"
SEEDS=1,2,3,4,5,6,7,8
"$R" submit --db "$DB" --q 1,1.05,2,3 --log10-inertial=-2 --seeds "$SEEDS" --particles 250 \
  --strain-equilibrate 5 --strain-average 5 > /dev/null
"$R" submit --db "$DB" --q 2 --log10-inertial=-2 --seeds "$SEEDS" --particles 250 \
  --strain-equilibrate 15 --strain-average 5 > /dev/null
"$R" submit --db "$DB" --q 3 --log10-inertial=-2 --seeds "$SEEDS" --particles 250 \
  --strain-equilibrate 20 --strain-average 5 > /dev/null
for _ in $(seq "$WORKERS"); do
  "$R" worker --db "$DB" --workdir "$OUT/work" --until-empty --quiet &
done
wait
/usr/bin/python3 scripts/accuracy.py --db "$DB" --seed-table-only \
  ${COMPARE_DB:+--compare-db "$COMPARE_DB"} --markdown "$OUT/seed_table.md"
