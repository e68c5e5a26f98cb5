#!/usr/bin/env bash
# The quick start (docs/guide/quickstart.md) as a user runs it: every ```sh
# block after its marker line, exactly as written, in order, in an empty
# folder, with the rodflow under test first on PATH. Then checks that each
# step left what the page says it leaves.
# Usage: quickstart.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
PAGE="$(cd "$(dirname "$0")/../.." && pwd)/docs/guide/quickstart.md"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

# The blocks after the marker, one script (the page's own words, nothing added).
awk '/<!-- quickstart test: every sh block below this line is run -->/ { on = 1 }
     on && /^```sh$/ { inblock = 1; next }
     inblock && /^```$/ { inblock = 0; print ""; next }
     inblock { print }' "$PAGE" > "$TMP/page.sh"
check "the page has blocks to run" test "$(grep -c '^rodflow' "$TMP/page.sh")" -ge 12

mkdir "$TMP/study"
start=$(date +%s)
(cd "$TMP/study" && PATH="$(dirname "$RODFLOW"):$PATH" bash -euo pipefail "$TMP/page.sh") \
  > "$TMP/out" 2> "$TMP/err"
rc=$?
took=$(( $(date +%s) - start ))
check "every command of the page succeeds (exit $rc)" test $rc -eq 0
[ $rc -eq 0 ] || { echo "--- stdout"; tail -20 "$TMP/out"; echo "--- stderr"; tail -20 "$TMP/err"; }
echo "quickstart: the page's commands took ${took} s"

S="$TMP/study"
check "1: the run printed mu" grep -qE '^  mu +[0-9.]+ \+- ' "$TMP/out"
check "2: submit said it created the database" grep -q "created the database 'study.db'" "$TMP/err"
check "2: six tasks done" test "$(sql "$S/study.db" "select count(*) from tasks where state = 'done'")" = 6
check "3: results lists six tasks" test "$(grep -cE '^[0-9]+ +[12] ' "$TMP/out")" -ge 6
check "3: the SQL query printed its header" grep -q "errors_not_converged" "$TMP/out"
check "4: the window is the campaign's" \
  test "$(sql "$S/study.db" "select value from settings where key = 'fit.i_min'")" = 0.02
check "4: curves fitted for both Q" \
  test "$(sql "$S/study.db" "select count(distinct q) from curves where fit = 'fixed' and quantity = 'mu'")" = 2
check "5: the figures" test -s "$S/figures/rheology_vs_I.png" -a -s "$S/figures/quasistatic_vs_Q.png"
check "5: the report page" grep -q "<h2>Results</h2>" "$S/report.html"
check "5: the report prints no path that does not exist" \
  bash -c "! grep -q 'rodflow-report-' '$TMP/out' '$TMP/err'"
check "6: the dump has frames" test "$(grep -c '^ITEM: TIMESTEP' "$S/rods.dump")" -ge 2
check "the page's costs hold: under 3 minutes" test $took -lt 180

echo "$pass passed, $fails failed"
test $fails -eq 0
