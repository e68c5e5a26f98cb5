#!/usr/bin/env bash
# Integration test: old files stay readable under the one vocabulary.
# - A schema-3 database written by the release before schema 4
#   (tests/data/schema-v3.sql, a dump of what that binary wrote) opens,
#   migrates to the current schema, keeps its results bit for bit, gains the
#   quantities table, the vocabulary's columns and the results_long view; its
#   task hashes are the ones this build computes (a resubmission adds nothing);
#   its queued task runs and stores every result quantity; its column
#   tasks.inertial_number is tasks.inertial (schema 9), values and views kept.
# - docs/reference/quantities.md and parameters.md hold `rodflow quantities`
#   and `rodflow parameters --format markdown`, and scripts/reference_docs.sh
#   --check finds every generated reference page up to date; every parameter
#   is an option.
# - The committed campaign data (docs/data/paper-campaign.csv) imports into a
#   fresh database with every row's hash checked, and exports again to the
#   same columns.
# Usage: schema_upgrade.sh path/to/rodflow
set -uo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
source "$HERE/harness.sh"
RODFLOW="$(realpath "$1")"
SRC="$(cd "$HERE/../.." && pwd)"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"

sqlite3 v3.db < "$SRC/tests/data/schema-v3.sql"
check "fixture is schema 3" test "$(sql v3.db 'pragma user_version')" = 3
before="$(sql v3.db "select task_id, quote(mu), quote(mu_err), quote(phi), quote(theta_av), quote(s), quote(z) from results order by task_id")"
hashes_before="$(sql v3.db "select params_hash from tasks order by id")"
inertial_before="$(sql v3.db "select id, quote(inertial_number) from tasks order by id")"
full_before="$(sql v3.db "select task_id, quote(q), quote(inertial), seed, quote(mu) from results_full order by task_id")"

"$RODFLOW" status --db v3.db > status.out 2>&1
check "status reads the old file" grep -q "done 3" status.out
check "migrated to the current schema" test "$(sql v3.db 'pragma user_version')" -ge 5
after="$(sql v3.db "select task_id, quote(mu), quote(mu_err), quote(phi), quote(theta_av), quote(s), quote(z) from results order by task_id")"
check "old results unchanged, bit for bit" test "$before" = "$after"
# Schema 9: tasks.inertial_number is tasks.inertial, the parameter's name;
# the views give the columns and rows they gave.
check "tasks.inertial_number is now tasks.inertial, bit for bit" test \
  "$inertial_before" = "$(sql v3.db "select id, quote(inertial) from tasks order by id")"
check "no column inertial_number left" test \
  "$(sql v3.db "select count(*) from pragma_table_info('tasks') where name = 'inertial_number'")" = 0
check "results_full gives the same q, inertial, seed and mu" test \
  "$full_before" = "$(sql v3.db "select task_id, quote(q), quote(inertial), seed, quote(mu) from results_full order by task_id")"
check "results_by_point names the inertial number inertial" test \
  "$(sql v3.db "select count(*) from results_by_point where inertial > 0")" -ge 1
check "quantities table from the vocabulary" test \
  "$(sql v3.db "select unit from quantities where name = 'theta_av'")" = degree
check "every results column of the vocabulary is described" test \
  "$(sql v3.db "select count(*) from quantities where result_column is not null")" = 12
check "results_long: one row per task and defined quantity" test \
  "$(sql v3.db "select count(*) from results_long")" = $((3 * 8 + 2 * 2))
check "results_long carries units" test \
  "$(sql v3.db "select unit from results_long where quantity = 'p' limit 1")" = "k / d"

# The same parameters hash to the same tasks: nothing is added.
SMALL=(--particles 100 --strain-equilibrate 0.2 --strain-average 0.3)
"$RODFLOW" submit --db v3.db --q 1,1.5 --inertial 0.1 --seeds 1 "${SMALL[@]}" > sub1.out
"$RODFLOW" submit --db v3.db --q 1.5 --inertial 0.05 --seeds 2 "${SMALL[@]}" > sub2.out
"$RODFLOW" submit --db v3.db --q 1 --inertial 0.05 --seeds 1 "${SMALL[@]}" > sub3.out
check "old task hashes are this build's" grep -q "^0 task(s) added, 2 already present" sub1.out
check "old task hashes are this build's (2)" grep -q "^0 task(s) added, 1 already present" sub2.out
check "old queued task found by hash" grep -q "^0 task(s) added, 1 already present" sub3.out
check "hashes unchanged" test "$hashes_before" = "$(sql v3.db "select params_hash from tasks order by id")"

# The old queued task runs with this build and stores every result column.
"$RODFLOW" worker --db v3.db --workdir w --until-empty --quiet 2> worker.err
check "the old queued task ran" test "$(sql v3.db "select count(*) from tasks where state = 'done'")" = 4
check "its results have p and the measured I" test \
  "$(sql v3.db "select count(*) from results where task_id = 4 and p > 0 and inertial_measured > 0")" = 1
check "its orientation is NULL (a sphere)" test \
  "$(sql v3.db "select count(*) from results where task_id = 4 and theta_av is null")" = 1
"$RODFLOW" results --db v3.db --format csv > res.csv
check "results lists the four tasks" test "$(wc -l < res.csv)" = 5
check "results header from the vocabulary" grep -q "^task_id,q,inertial,seed,mu,mu_err,n1,n1_err" res.csv

# The committed campaign data: every row imports with its hash checked.
DATA="$SRC/docs/data/paper-campaign.csv"
if [ -f "$DATA" ]; then
  rows=$(($(wc -l < "$DATA") - 1))
  "$RODFLOW" import-results --db campaign.db "$DATA" > imp.out 2>&1
  check "campaign data imports ($rows rows)" grep -q "^$rows row(s): $rows new done task(s)" imp.out
  "$RODFLOW" export-results --db campaign.db --out again.csv > /dev/null
  check "export writes the committed columns" test "$(head -1 "$DATA")" = "$(head -1 again.csv)"
  check "export writes the committed rows" test "$(wc -l < again.csv)" = "$(wc -l < "$DATA")"
fi

# The reference table of output quantities is the vocabulary's.
"$RODFLOW" quantities --format markdown > vocabulary.md
check "docs/reference/quantities.md holds rodflow quantities --format markdown" \
  /usr/bin/python3 -c 'import sys; sys.exit(open(sys.argv[1]).read() not in open(sys.argv[2]).read())' \
  vocabulary.md "$SRC/docs/reference/quantities.md"
"$RODFLOW" quantities --format json > vocabulary.json
check "quantities as JSON" /usr/bin/python3 -c 'import json, sys; q = json.load(open(sys.argv[1])); sys.exit(not any(x["name"] == "mu" and x["fit"] == "alpha" for x in q))' vocabulary.json

# The reference table of run parameters is the vocabulary's, and every
# parameter with an option is an option of run (and so a TOML key).
"$RODFLOW" parameters --format markdown > parameters.md
check "docs/reference/parameters.md holds rodflow parameters --format markdown" \
  /usr/bin/python3 -c 'import sys; sys.exit(open(sys.argv[1]).read() not in open(sys.argv[2]).read())' \
  parameters.md "$SRC/docs/reference/parameters.md"
# Every generated reference page (parameters, quantities, the --help of
# every subcommand) is this binary's output.
check "docs/reference/ is up to date (scripts/reference_docs.sh --check)" \
  "$SRC/scripts/reference_docs.sh" "$RODFLOW" --check
"$RODFLOW" parameters --format json > parameters.json
"$RODFLOW" run --help > run_help.txt
check "every parameter is an option of run" /usr/bin/python3 -c '
import json, sys
help = open(sys.argv[2]).read()
missing = [p["option"] for p in json.load(open(sys.argv[1])) if p["option"] + " " not in help]
print("missing:", missing) if missing else None
sys.exit(bool(missing))' parameters.json run_help.txt

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
