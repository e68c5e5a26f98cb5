#!/usr/bin/env bash
# rodflow error-windows through the real executable: a small run's output.h5
# cut into windows; the table and the CSV carry one row per quantity with
# the window count the strains give, the CSV's numbers agree with the table,
# the (constant) orientation of spheres is skipped with its reason, and bad
# input names the value and what is allowed (exit 2).
# Usage: error_windows.sh path/to/rodflow
set -uo pipefail
RODFLOW="$1"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
fails=0 passes=0
check() {  # check NAME CONDITION...
  local name="$1"; shift
  if "$@"; then echo "ok: $name"; passes=$((passes + 1)); else echo "FAIL: $name"; fails=$((fails + 1)); fi
}

# Spheres, fixed strains 0.5 + 2, a sample every strain 0.01: 200 averaged samples.
"$RODFLOW" run --q 1 --inertial 0.05 --particles 200 --strain-equilibrate 0.5 \
  --strain-average 2 --sample-strain 0.01 --quiet --out "$TMP/out.h5" > /dev/null
check "run exits 0" test $? -eq 0

"$RODFLOW" error-windows --input "$TMP/out.h5" --window-strain 0.5 > "$TMP/table.md"
check "table exits 0" test $? -eq 0
check "header: 4 windows of strain 0.5 from strain 0.5" \
  grep -Eq "from strain 0\.5[0-9]* to 2\.[0-9]+, 4 windows of strain 0\.[45]" "$TMP/table.md"
check "table: one row per default quantity" \
  test "$(grep -Ec '^\| (mu|n1|n2|p|phi|z|theta_av|s) \|' "$TMP/table.md")" -eq 8
check "table: the spheres' orientation is constant, not checked" \
  grep -q '^| theta_av | 0 | constant: nothing to check |' "$TMP/table.md"
check "table: mu's row has 4 windows and a ratio" \
  grep -Eq '^\| mu \| [-0-9.e]+ \| [0-9.e-]+ \| [0-9.e-]+ \| 4 \| [0-9.e-]+ \| [0-9.e-]+ \| [0-9.]+ \|$' \
  "$TMP/table.md"

"$RODFLOW" error-windows --input "$TMP/out.h5" --window-strain 0.5 --quantities mu,phi \
  --format csv > "$TMP/w.csv"
check "csv exits 0" test $? -eq 0
check "csv: header and two rows of 10 fields" \
  test "$(awk -F, 'NF == 10' "$TMP/w.csv" | wc -l)" -eq 3
# The ratio is sd / rms, and mu's mean is the table's (to its 6 digits). A
# window that does not divide the averaged part leaves a short tail unused.
check "csv: ratio = sd of means / rms error" \
  awk -F, 'NR > 1 {r = $7 / $8; if ((r - $9) ^ 2 > 1e-20) bad = 1} END {exit bad}' "$TMP/w.csv"
mu_csv=$(awk -F, '$1 == "mu" {printf "%.6g", $2}' "$TMP/w.csv")
check "csv: mu's mean as in the table ($mu_csv)" grep -q "^| mu | $mu_csv |" "$TMP/table.md"

"$RODFLOW" error-windows --input "$TMP/out.h5" --quantities mu,nosuch 2> "$TMP/err" > /dev/null
check "unknown quantity: exit 2" test $? -eq 2
check "unknown quantity: named, with the allowed ones" \
  grep -q "'nosuch' is not an averaged series.*allowed: mu, n1" "$TMP/err"
"$RODFLOW" error-windows --input "$TMP/out.h5" --window-strain 1.5 2> "$TMP/err" > /dev/null
check "a window too long for 2 windows: exit 2" test $? -eq 2
check "a window too long: the value and the allowed range" \
  grep -q "window-strain = 1.5: .*at least 2 windows.*allowed 0\.0349[0-9]* to 1\.004" "$TMP/err"
"$RODFLOW" error-windows --input "$TMP/out.h5" --window-strain 0 2> "$TMP/err" > /dev/null
check "window 0: exit 2" test $? -eq 2
check "window 0: the value and the range" grep -q "'0' is not allowed: a finite number in (0," "$TMP/err"
"$RODFLOW" error-windows --input "$TMP/out.h5" --quantities strain 2> "$TMP/err" > /dev/null
check "the strain axis is not a quantity to check: exit 2" test $? -eq 2
"$RODFLOW" error-windows --input "$TMP/out.h5" --window-strain 5 --window-strain 0.5 > /dev/null
check "a repeated option: the later one wins" test $? -eq 0
"$RODFLOW" error-windows --input "$TMP/out.h5" --quantities theta_av --window-strain 0.5 \
  --format csv > "$TMP/c.csv"
check "csv: a skipped quantity says why" grep -q '^theta_av,0,,,,,,,,constant$' "$TMP/c.csv"

echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
