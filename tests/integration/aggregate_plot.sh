#!/usr/bin/env bash
# Integration test: a small real campaign -> rodflow aggregate -> curves
# table and views -> rodflow plot makes non-empty figures.
# Usage: aggregate_plot.sh path/to/rodflow
set -uo pipefail
RODFLOW="$(realpath "$1")"
TMP="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$TMP"' EXIT
cd "$TMP"
fails=0
pass=0
check() {
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else echo "FAIL: $name"; fails=$((fails + 1)); fi
}
sql() { sqlite3 -batch -noheader "$@"; }

SMALL=(--particles 120 --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02)
"$RODFLOW" submit --db c.db --q 1,1.5 --inertial 0.2,0.1,0.05,0.025 --seeds 1 "${SMALL[@]}" > /dev/null
"$RODFLOW" submit --db c.db --q 1 --inertial 0.2 --seeds 2 "${SMALL[@]}" > /dev/null
"$RODFLOW" submit --db c.db --q 2 --inertial 0.2,0.1 --seeds 1 "${SMALL[@]}" --particles 200 \
  --dissipation-map > /dev/null
"$RODFLOW" worker --db c.db --workdir w --until-empty --quiet &
"$RODFLOW" worker --db c.db --workdir w --until-empty --quiet &
wait
out2="w/task-$(sql c.db "select max(id) from tasks where q = 2")/output.h5"
check "dissipation map stored in the task's HDF5 file" \
  bash -c "h5dump -H '$out2' 2>/dev/null | grep -q 'power_density' || ! command -v h5dump >/dev/null"
check "campaign done" test "$(sql c.db "select count(*) from tasks where state='done'")" = 11

# Seeds of the same (Q, I) are combined in the view.
check "view averages seeds" test \
  "$(sql c.db "select seeds from results_by_point where q = 1 and inertial = 0.2")" = 2
"$RODFLOW" aggregate --db c.db --i-min 0.02 --i-max 0.3 > agg.out 2>&1
rc=$?
check "aggregate exits 0 (got $rc)" test $rc -eq 0
for qty in mu n1 n2 phi z; do
  check "curves: fixed fit of $qty for Q = 1" test \
    "$(sql c.db "select count(*) from curves where q = 1 and quantity = '$qty' and fit = 'fixed'")" = 1
done
check "curves: free-alpha fit beside the fixed one" test \
  "$(sql c.db "select count(*) from curves where q = 1.5 and quantity = 'mu' and fit = 'free'")" = 1
check "curves: Z uses alpha 0.5" test \
  "$(sql c.db "select alpha from curves where q = 1 and quantity = 'z' and fit = 'fixed'")" = 0.5
check "curves: 4 points for Q = 1" test \
  "$(sql c.db "select points from curves where q = 1 and quantity = 'mu' and fit = 'fixed'")" = 4
check "too few points: clear message" grep -q "too few points for a fit: 2 given, 3 needed" agg.out
check "too few points: no number stored" test \
  "$(sql c.db "select count(*) from curves where q = 2")" = 0
check "curves_fixed view" test "$(sql c.db "select count(*) from curves_fixed")" = 10
"$RODFLOW" aggregate --db c.db --i-min 0.5 --i-max 0.1 > bad.out 2>&1
check "bad I range rejected" test $? -eq 2

if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  "$RODFLOW" plot --db c.db --out figs --workdir w > plot.out 2>&1
  rc=$?
  check "plot exits 0 (got $rc)" test $rc -eq 0
  for f in rheology_vs_I quasistatic_vs_Q orientation dissipation_maps; do
    check "figure $f.png non-empty" test -s "figs/$f.png"
    check "figure $f.svg non-empty" test -s "figs/$f.svg"
  done
else
  echo "SKIP: python3-matplotlib not installed, plot not tested"
fi

echo "$pass passed, $fails failed"
test $fails -eq 0
