#!/usr/bin/env bash
# `rodflow campaign` with campaign files (issue 30):
# - config/campaigns/nagy2017.toml: after importing the committed
#   docs/data/paper-campaign.csv (the file's data key), `campaign plan`
#   finds every committed point done (the task hashes of the file are those
#   that the former paper-campaign shell script queued before this file replaced it) and
#   nothing else in the database;
# - config/campaigns/systematics.toml: with the committed
#   docs/data/systematics.csv imported, exactly the CSV's tasks done (hash
#   for hash: the shell loop that ran them first, scripts/systematics.sh,
#   is retired to its table), no task of the CSV outside the file;
# - bad campaign files refused (exit 2) naming the file, the key, the value
#   and what is allowed, with no database written;
# - config/campaigns/tiny.toml (2 Q x 2 I x 1 seed, N = 150, longer
#   averages here) run end to end by `campaign run --workers 2`: twice =
#   once, a kill -9 of the run in the middle then a second run completes
#   with the results of a calm run, bit for bit; status, report, export and
#   import.
# Usage: campaign_file.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
R="$(realpath "$1")"
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
TMP="$(mktemp -d)"
RUNNER=""
cleanup() {
  [ -n "$RUNNER" ] && kill -9 "$RUNNER" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT

# --- the paper's campaign: every committed point done ----------------------
rows=$(($(/usr/bin/python3 -c "import csv,sys; print(sum(1 for _ in csv.DictReader(open(sys.argv[1]))))" \
  "$SRC/docs/data/paper-campaign.csv")))
"$R" campaign plan "$SRC/config/campaigns/nagy2017.toml" --db "$TMP/paper.db" --passes all \
  > "$TMP/plan-all" 2> "$TMP/plan-all.err"
check "nagy2017: plan --passes all exits 0" test $? -eq 0
check "nagy2017: the committed data imported ($rows rows)" \
  grep -q "^data .*paper-campaign.csv: $rows row(s): $rows new done task(s)" "$TMP/plan-all"
check "nagy2017: every task of every pass done, none to run" \
  grep -q "^$rows task(s) in the plan: $rows done, 0 to run" "$TMP/plan-all"
check "nagy2017: no committed task outside the file's passes" \
  bash -c "! grep -q 'other task(s)' '$TMP/plan-all'"
check "nagy2017: the two repairs found and done" grep -q "^repairs: 2 task(s), 2 done, 0 to run" "$TMP/plan-all"
grep -q "^$rows task(s) in the plan: $rows done, 0 to run" "$TMP/plan-all" || tail -30 "$TMP/plan-all"
"$R" campaign plan "$SRC/config/campaigns/nagy2017.toml" --db "$TMP/paper.db" --workers 2 \
  > "$TMP/plan" 2>&1
check "nagy2017: plan (passes 1-5) exits 0" test $? -eq 0
check "nagy2017: passes 1-5 and the repairs done, none to run" \
  grep -qE "^[0-9]+ task\(s\) in the plan: ([0-9]+) done, 0 to run" "$TMP/plan"
check "nagy2017: pass 6 (optional) is the rest of the data" \
  grep -q "the database holds 10 other task(s) (10 done), not in the selected passes" "$TMP/plan"
check "nagy2017: plan queued nothing" \
  test "$(sql "$TMP/paper.db" "select count(*) from tasks where state != 'done'")" = 0
check "nagy2017: the data file is untouched" git -C "$SRC" diff --quiet -- docs/data/paper-campaign.csv

# --- bad campaign files ----------------------------------------------------
cat > "$TMP/good-head.toml" << 'EOF'
name = "bad"
[defaults]
particles = 150
strain-average = 1
EOF
refused() {  # refused NAME FILE-BODY PATTERN...: exit 2, a message with every pattern, no db
  local name="$1" body="$2"; shift 2
  printf '%s\n' "$body" > "$TMP/bad.toml"
  "$R" campaign plan "$TMP/bad.toml" --db "$TMP/bad.db" > "$TMP/bad.out" 2> "$TMP/bad.err"
  local rc=$?
  local ok=1
  [ $rc -eq 2 ] || ok=0
  grep -q "bad.toml" "$TMP/bad.err" || ok=0
  local p
  for p in "$@"; do grep -qF -- "$p" "$TMP/bad.err" || ok=0; done
  [ ! -e "$TMP/bad.db" ] || ok=0
  [ $ok = 1 ] || { echo "--- $name: exit $rc"; cat "$TMP/bad.err"; }
  check "refused: $name" test $ok = 1
}
PASS='[[pass]]
name = "p"
[[pass.block]]
q = [1]
log10-inertial = [-1]'
refused "an unknown top-level key" "nmae = \"x\"
$PASS" "unknown key 'nmae'" "did you mean 'name'?" "allowed keys"
refused "an unknown run parameter" "$(cat "$TMP/good-head.toml")
partciles = 3
$PASS" "unknown key 'partciles'" "did you mean 'particles'?" "line 5"
refused "a value out of range" "$(cat "$TMP/good-head.toml")
$PASS
restitution = 1.5" "key 'restitution' = 1.5" "(0, 1]"
refused "an integer parameter given a fraction" "$(cat "$TMP/good-head.toml")
$PASS
theta-bins = 2.5" "key 'theta-bins' = 2.5" "integer"
refused "a list where one value goes" "$(cat "$TMP/good-head.toml")
$PASS
strain-max = [1, 2]" "key 'strain-max' = [1, 2]" "one value"
refused "a word for a list of numbers" "name = \"x\"
[[pass]]
name = \"p\"
[[pass.block]]
q = \"two\"
log10-inertial = [-1]" "key 'q' = \"two\"" "a number"
refused "a rod task under the floor of its averaging strain" "name = \"x\"
[floors]
strain-average-rods = 5
[[pass]]
name = \"p\"
[[pass.block]]
q = [2]
log10-inertial = [-1]
particles = 200
strain-average = 2" "key 'strain-average' = 2" "at least 5 for the task Q = 2" "[floors] strain-average-rods"
refused "a fresh rod packing averaged too early" "name = \"x\"
[floors]
strain-steady-min-rods = 20
[[pass]]
name = \"p\"
[[pass.block]]
q = [2]
log10-inertial = [-1]
particles = 200
target-error = 0.01
strain-steady-min = 5" "key 'strain-steady-min' = 5" "a chain's first task" "[floors] strain-steady-min-rods"
refused "a warm start averaged too soon after the step in I" "name = \"x\"
[floors]
strain-steady-min-warm = 2
[[pass]]
name = \"p\"
[[pass.block]]
q = [2]
log10-inertial = [-1, -1.5]
particles = 200
warm-start = true
target-error = 0.01" "key 'strain-steady-min-warm' = 0" "a chained task" "[floors] strain-steady-min-warm"
# The campaign files in config/ are all accepted (floors met) and plan what
# their comments say.
for f in "$SRC"/config/campaigns/*.toml; do
  "$R" campaign plan "$f" --db "$TMP/plan-$(basename "$f").db" > "$TMP/plan.out" 2> "$TMP/plan.err"
  check "config/campaigns/$(basename "$f") is accepted" test $? -eq 0
done
"$R" campaign plan "$SRC/config/campaigns/nagy2017-defended.toml" --db "$TMP/def.db" > "$TMP/def.out"
check "nagy2017-defended.toml: 129 tasks, 3 seeds at each of the 43 points (Q = 4 at 3 I)" \
  grep -q "^129 task(s) in the plan" "$TMP/def.out"

# --- the systematics: systematics.toml's tasks are the committed ones
# The study ran first as a shell loop (scripts/systematics.sh, now only its
# table), with the file's hashes: the committed docs/data/systematics.csv is
# done in the file's plan, hash for hash, and no task of it lies outside.
sysn=30  # the loop's 28 and pass n2000-q1_05
"$R" campaign plan "$SRC/config/campaigns/systematics.toml" --db "$TMP/sys-plan.db" > "$TMP/sys-plan.out" 2>&1
check "systematics.toml: $sysn tasks in the plan" grep -q "^$sysn task(s) in the plan" "$TMP/sys-plan.out"
sysrows=$(($(/usr/bin/python3 -c "import csv,sys; print(sum(1 for _ in csv.DictReader(open(sys.argv[1]))))" \
  "$SRC/docs/data/systematics.csv")))
"$R" import-results --db "$TMP/sys.db" "$SRC/docs/data/systematics.csv" > /dev/null 2>&1
"$R" campaign plan "$SRC/config/campaigns/systematics.toml" --db "$TMP/sys.db" > "$TMP/sys.out" 2>&1
check "systematics.toml: with docs/data/systematics.csv, its $sysrows task(s) done, the rest to run" \
  grep -q "^$sysn task(s) in the plan: $sysrows done, $((sysn - sysrows)) to run" "$TMP/sys.out"
check "systematics.toml: no task of the CSV outside the file" \
  bash -c "! grep -q 'other task(s)' '$TMP/sys.out'"
"$R" campaign submit "$SRC/config/campaigns/systematics.toml" --db "$TMP/sys.db" > /dev/null 2>&1
csvhashes=$(/usr/bin/python3 -c "import csv,sys; print('\n'.join(sorted(r['params_hash'] for r in csv.DictReader(open(sys.argv[1])))))" \
  "$SRC/docs/data/systematics.csv")
check "systematics.toml: the done tasks are the CSV's, hash for hash" \
  test "$(sql "$TMP/sys.db" "select params_hash from tasks where state = 'done' order by params_hash")" = "$csvhashes"
check "systematics.toml: with the CSV submitted, $sysn tasks in all" \
  test "$(sql "$TMP/sys.db" "select count(*) from tasks")" = "$sysn"
"$SRC/scripts/systematics.sh" run > "$TMP/sys-run.out" 2>&1
sysrc=$?
check "systematics.sh: the retired loop's command refused (exit 2), naming campaign run" \
  bash -c "test $sysrc -eq 2 && grep -q 'campaign run config/campaigns/systematics.toml' '$TMP/sys-run.out'"
check "systematics.toml: the data file is untouched" \
  git -C "$SRC" diff --quiet -- docs/data/systematics.csv

# The fit's rows (item 4g) on the committed campaign: the paper's fit is
# aggregate's, and the shared free exponent is the chi2 minimum of its grid.
(cd "$SRC" && RODFLOW="$R" scripts/fit_systematics.sh --out "$TMP/fits.md") > /dev/null 2>&1
check "fit_systematics.sh: 7 fits in the table" \
  test "$(grep -c '^| alpha' "$TMP/fits.md")" = 7
"$R" import-results --db "$TMP/fit.db" "$SRC/docs/data/paper-campaign.csv" > /dev/null 2>&1
"$R" aggregate --db "$TMP/fit.db" --i-min 3.1e-4 --i-max 1.01e-2 > /dev/null 2>&1
d04=$(/usr/bin/python3 -c "
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
v = dict(c.execute(\"select q, value from curves where fit = 'fixed' and quantity = 'mu' and q in (1, 2)\"))
print(f'{v[2.0] - v[1.0]:+.4f}')" "$TMP/fit.db")
check "fit_systematics.sh: the paper's fit gives aggregate's mu_c(2) - mu_c(1) ($d04)" \
  grep -q "^| alpha 0.4 (Z 0.5), 10^-3.5..10^-2, as the paper | $d04 ± " "$TMP/fits.md"
check "fit_systematics.sh: the shared exponent inside its grid, its interval around it" \
  /usr/bin/python3 -c "
import re, sys
m = re.search(r'free: ([0-9.]+) \[([0-9.]+), ([0-9.]+)\]', open(sys.argv[1]).read())
a, lo, hi = map(float, m.groups())
sys.exit(0 if 0.2 < a < 1.0 and lo <= a <= hi else 1)" "$TMP/fits.md"
"$SRC/scripts/fit_systematics.sh" --data "$TMP/none.csv" > /dev/null 2> "$TMP/fits.err"
check "fit_systematics.sh: a missing --data refused, naming it" grep -q "none.csv' does not exist" "$TMP/fits.err"

# The warm starts' floor met: the chained tasks (only they) wait strain 2.
printf '%s\n' 'name = "w"' '[floors]' 'strain-steady-min-warm = 2' '[[pass]]' 'name = "p"' \
  '[[pass.block]]' 'q = [2]' 'log10-inertial = [-1, -1.5]' 'particles = 200' 'warm-start = true' \
  'target-error = 0.01' 'strain-steady-min-warm = 2' > "$TMP/warm.toml"
"$R" campaign submit "$TMP/warm.toml" --db "$TMP/warm.db" > /dev/null
check "strain-steady-min-warm: the child waits strain 2 after the step, its parent does not" test \
  "$(sqlite3 "$TMP/warm.db" "select group_concat(coalesce(json_extract(params_json, '$.strain_steady_min'), 0) || ':' || (parent_id is not null)) from (select * from tasks order by id)")" = "0:0,2:1"
"$R" submit --db "$TMP/warm2.db" --q 2 --inertial 0.1 --particles 200 --strain-steady-min-warm 2 \
  > /dev/null 2> "$TMP/warm2.err"
check "submit --strain-steady-min-warm without --warm-start is refused" \
  grep -q "needs --warm-start" "$TMP/warm2.err"
refused "a switch given a number" "$(cat "$TMP/good-head.toml")
warm-start = 1
$PASS" "key 'warm-start' = 1" "true or false"
refused "a bad log range" "$(cat "$TMP/good-head.toml")
[[pass]]
name = \"p\"
[[pass.block]]
q = [1]
log10-inertial-range = [-1, -2]" "key 'log10-inertial-range' = [-1, -2]" "[from, to, points]"
refused "an unknown stop reason" "$(cat "$TMP/good-head.toml")
[repair]
stop-reason = \"tired\"
strain-max = 100
$PASS" "key 'stop-reason' = \"tired\"" "max_strain_not_steady or max_strain"
refused "a fit window upside down" "$(cat "$TMP/good-head.toml")
[fit]
i-min = 0.1
i-max = 0.01
$PASS" "key 'i-min' = 0.1" "i-min < i-max"
refused "no pass" "$(cat "$TMP/good-head.toml")" "key 'pass'" "at least one [[pass]]"
refused "a key given twice" "$(cat "$TMP/good-head.toml")
particles = 200
$PASS" "bad.toml:5:" "key 'particles' is given twice (first on line 3)"
refused "a task that validate() refuses" "$(cat "$TMP/good-head.toml")
[[pass]]
name = \"p\"
[[pass.block]]
q = [3]
particles = 20
log10-inertial = [-1]" "pass 'p' block 1" "too few particles"
refused "an unknown key of a pass" "$(cat "$TMP/good-head.toml")
[[pass]]
name = \"p\"
optinal = true
[[pass.block]]
q = [1]
log10-inertial = [-1]" "unknown key 'optinal'" "did you mean 'optional'?"
REFINE='[refine]
quantity = "mu"
target-error-quasistatic = 0.01'
refused "an unknown key of [refine]" "$(cat "$TMP/good-head.toml")
$PASS
$REFINE
cpu-budget-hour = 2" "[refine]: unknown key 'cpu-budget-hour'" "did you mean 'cpu-budget-hours'?" \
  "allowed keys of [refine]: quantity, target-error-quasistatic, cpu-budget-hours, max-seeds, strain-steady-min"
refused "[refine] without its budget" "$(cat "$TMP/good-head.toml")
$PASS
$REFINE" "[refine]: key 'cpu-budget-hours' = (none)" "it is required"
refused "[refine] on a quantity without a quasi-static fit" "$(cat "$TMP/good-head.toml")
$PASS
[refine]
quantity = \"tau\"
target-error-quasistatic = 0.01
cpu-budget-hours = 2" "key 'quantity' = \"tau\"" "one of mu, n1, n2, phi, z"
refused "[refine] without a quantity" "$(cat "$TMP/good-head.toml")
$PASS
[refine]
target-error-quasistatic = 0.01
cpu-budget-hours = 2" "key 'quantity' = (none)" "a string: it is required"
refused "[refine] with a target error of 0" "$(cat "$TMP/good-head.toml")
$PASS
[refine]
quantity = \"mu\"
target-error-quasistatic = 0
cpu-budget-hours = 2" "key 'target-error-quasistatic' = 0" "a number in (0, 1e6]"
refused "[refine] with a negative budget" "$(cat "$TMP/good-head.toml")
$PASS
$REFINE
cpu-budget-hours = -3" "key 'cpu-budget-hours' = -3" "a number in (0, 1e9]"
refused "[refine] with a fraction of a seed" "$(cat "$TMP/good-head.toml")
$PASS
$REFINE
cpu-budget-hours = 2
max-seeds = 2.5" "key 'max-seeds' = 2.5" "an integer in [1, 1000]"
refused "[refine]'s new seeds under the floor of a fresh packing" "name = \"x\"
[floors]
strain-steady-min-rods = 20
[[pass]]
name = \"p\"
[[pass.block]]
q = [2]
log10-inertial = [-1]
particles = 200
target-error = 0.01
strain-steady-min = 20
$REFINE
cpu-budget-hours = 2
strain-steady-min = 5" "key 'strain-steady-min' = 5" "at least 20: the new seeds are fresh packings ([floors] strain-steady-min-rods)"
refused "[refine]'s wait for tasks of the fixed protocol" "$(cat "$TMP/good-head.toml")
$PASS
$REFINE
cpu-budget-hours = 2
strain-steady-min = 5" "key 'strain-steady-min' = 5" "only where every task stops automatically" \
  "pass 'p' block 1 (line 7) has the fixed protocol"
refused "[refine] as a value" "refine = 3
$(cat "$TMP/good-head.toml")
$PASS" "key 'refine' = 3" "a table"
"$R" campaign plan "$SRC/config/campaigns/tiny.toml" --db "$TMP/none.db" --passes coarse,nope \
  > /dev/null 2> "$TMP/bad.err"
check "refused: an unknown pass name (exit 2, the passes listed)" \
  bash -c "[ $? -eq 2 ] && grep -q \"'nope' is not a pass\" '$TMP/bad.err' && grep -q 'its passes: coarse, fine' '$TMP/bad.err'"

{ echo 'data = "no-such-folder/data.csv"'; cat "$SRC/config/campaigns/tiny.toml"; } > "$TMP/nodata.toml"
"$R" campaign run "$TMP/nodata.toml" --db "$TMP/nodata.db" > /dev/null 2> "$TMP/bad.err"
check "refused: run with a data file in a missing folder (exit 2, nothing written)" \
  bash -c "[ $? -eq 2 ] && grep -q \"folder '.*no-such-folder' does not exist\" '$TMP/bad.err' && [ ! -e '$TMP/nodata.db' ]"

# --- the tiny campaign, end to end -----------------------------------------
# Longer averages than the file's, so that a run can be killed in the middle.
tiny() {  # tiny NAME: a copy of tiny.toml with its own data file
  { echo "data = \"$1-data.csv\""; sed 's/^strain-average = 1$/strain-average = 5/' \
      "$SRC/config/campaigns/tiny.toml"; } > "$TMP/$1.toml"
}
tiny calm
"$R" campaign run "$TMP/calm.toml" --db "$TMP/calm.db" --workers 2 > "$TMP/run1" 2>&1
check "tiny: campaign run exits 0" test $? -eq 0
check "tiny: 4 tasks done" test "$(sql "$TMP/calm.db" "select count(*) from tasks where state = 'done'")" = 4
check "tiny: the data exported after the tasks (4 rows)" \
  test "$(($(wc -l < "$TMP/calm-data.csv") - 1))" = 4
check "tiny: run ends with the study's status" grep -qE "^all +\[#+\] +4/4 +done" "$TMP/run1"
attempts=$(sql "$TMP/calm.db" "select count(*) from attempts")
cp "$TMP/calm-data.csv" "$TMP/calm-data.first"
"$R" campaign run "$TMP/calm.toml" --db "$TMP/calm.db" --workers 2 > "$TMP/run2" 2>&1
check "tiny: a second run exits 0" test $? -eq 0
check "tiny: a second run adds nothing" grep -q "campaign 'tiny': 0 task(s) added" "$TMP/run2"
check "tiny: a second run runs nothing" \
  test "$(sql "$TMP/calm.db" "select count(*) from attempts")" = "$attempts"
check "tiny: a second run leaves the data as it was" cmp -s "$TMP/calm-data.csv" "$TMP/calm-data.first"
"$R" campaign submit "$TMP/calm.toml" --db "$TMP/calm.db" > "$TMP/submit" 2>&1
check "tiny: submit again adds nothing" grep -q "0 task(s) added, 6 already present" "$TMP/submit"

# A kill -9 of the run while a task runs (with a checkpoint), then a run again.
tiny killed
setsid "$R" campaign run "$TMP/killed.toml" --db "$TMP/killed.db" --workers 2 \
  --checkpoint-minutes 0.005 > "$TMP/run-killed" 2>&1 &
RUNNER=$!
for _ in $(seq 1 600); do
  n=$(sql "$TMP/killed.db" "select count(*) from tasks where state = 'running' and checkpoint_step > 0" 2>/dev/null || echo 0)
  [ "${n:-0}" -ge 1 ] && break
  sleep 0.05
done
workers=$(pgrep -P "$RUNNER" | tr '\n' ' ')
kill -9 "$RUNNER"
wait "$RUNNER" 2>/dev/null
RUNNER=""
check "kill: a task was running with a checkpoint when killed" test "${n:-0}" -ge 1
for _ in $(seq 1 200); do  # its workers got SIGTERM: they hand their tasks back and exit
  alive=0
  for w in $workers; do kill -0 "$w" 2>/dev/null && alive=1; done
  [ $alive = 0 ] && break
  sleep 0.05
done
check "kill: the run's workers stopped with it" test $alive = 0
check "kill: no task left running" \
  test "$(sql "$TMP/killed.db" "select count(*) from tasks where state = 'running'")" = 0
"$R" campaign status "$TMP/killed.toml" --db "$TMP/killed.db" --workers 2 > "$TMP/status-mid" 2>&1
check "status: exits 0 in the middle" test $? -eq 0
check "status: a progress bar short of the end" grep -qE "^all +\[[#.]*\.\] +[0-3]/4 +done" "$TMP/status-mid"
check "status: CPU spent against planned" grep -qE "^CPU: .* spent of .* planned" "$TMP/status-mid"
check "status: an ETA" grep -qE "^ETA: no worker is running; .* on 2 worker\(s\)" "$TMP/status-mid"
"$R" campaign run "$TMP/killed.toml" --db "$TMP/killed.db" --workers 2 > "$TMP/run-resumed" 2>&1
check "kill: a run again exits 0" test $? -eq 0
check "kill: then 4 tasks done" \
  test "$(sql "$TMP/killed.db" "select count(*) from tasks where state = 'done'")" = 4
check "kill: a task resumed from its checkpoint" \
  test "$(sql "$TMP/killed.db" "select count(*) from attempts")" -gt 4
results() { sql "$1" "select t.q, t.inertial, r.mu, r.phi, r.z, r.n1, r.steps from results r join tasks t on t.id = r.task_id order by t.q, t.inertial"; }
check "kill: the results are the calm run's, bit for bit" \
  test "$(results "$TMP/killed.db")" = "$(results "$TMP/calm.db")"
"$R" campaign status "$TMP/killed.toml" --db "$TMP/killed.db" > "$TMP/status-end" 2>&1
check "status: 4/4 at the end" grep -qE "^all +\[#+\] +4/4 +done" "$TMP/status-end"
check "status: nothing left" grep -q "^ETA: nothing left" "$TMP/status-end"

# report, export, import
"$R" campaign report "$TMP/calm.toml" --db "$TMP/calm.db" --out "$TMP/report.html" \
  > "$TMP/report" 2>&1
check "report: exits 0" test $? -eq 0
check "report: the page written" grep -q "<html" "$TMP/report.html"
check "report: the file's fit window stored" \
  test "$(sql "$TMP/calm.db" "select value from settings where key = 'fit.i_min'")" = 0.01
"$R" campaign report "$TMP/calm.toml" --db "$TMP/calm.db" --out "$TMP/report.html" \
  > /dev/null 2>&1
check "report: an existing page needs --force" test $? -eq 2
"$R" campaign export "$TMP/calm.toml" --db "$TMP/calm.db" --out "$TMP/out.csv" > /dev/null 2>&1
check "export: --out written" test "$(($(wc -l < "$TMP/out.csv") - 1))" = 4
"$R" campaign import "$TMP/calm.toml" --db "$TMP/other.db" "$TMP/out.csv" > "$TMP/import" 2>&1
check "import: the file's data and the CSV given" grep -q "8 row(s): 4 new done task(s)" "$TMP/import"
"$R" campaign plan "$TMP/calm.toml" --db "$TMP/other.db" > "$TMP/plan-other" 2>&1
check "import: then plan finds all done" grep -q "^4 task(s) in the plan: 4 done, 0 to run" "$TMP/plan-other"

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
