#!/usr/bin/env bash
# Sets up, builds and runs a tiny campaign on the built-in example: a sweep
# of frictionless spheres and rods (Q = 1, 1.5; I = 10^-1.5, 10^-1.25),
# two workers sharing one SQLite database, then `status`, `results` and the
# HTML report (demo-campaign/report.html: open it in a browser). Takes a few
# minutes on 2 cores. Everything goes to demo-campaign/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
R=./build/jobrunner/rodflow
OUT=demo-campaign
rm -rf "$OUT"
mkdir -p "$OUT"
$R submit --db "$OUT/campaign.db" --config config/demo.toml --q 1,1.5 --log10-inertial=-1.25,-1.5
$R worker --db "$OUT/campaign.db" --workdir "$OUT/work" --until-empty --quiet &
$R worker --db "$OUT/campaign.db" --workdir "$OUT/work" --until-empty --quiet &
wait
$R status --db "$OUT/campaign.db"
$R results --db "$OUT/campaign.db"
# The tiny campaign's I are far above the paper's fit window: fit over its own.
$R report --db "$OUT/campaign.db" --workdir "$OUT/work" --out "$OUT/report.html" \
  --i-min 0.03 --i-max 0.06
echo "demo: the report is $(realpath "$OUT/report.html"): open it in a browser"
