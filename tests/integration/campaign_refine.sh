#!/usr/bin/env bash
# A campaign file's [refine] (issue 30: a target error on a quasi-static
# value with a CPU budget, what `rodflow refine` does, as part of the plan),
# end to end on a tiny study (2 Q x 3 I x 1 seed, N = 150, fixed strains):
# - `campaign plan` shows each curve's state after the grid (not yet
#   fittable on an empty database; the error of mu_c once the passes ran);
# - `campaign run` runs the passes, then refine rounds (new seeds, cold
#   starts, where the error of mu_c is above the target) until every curve
#   is at the target or the refinement's own budget is spent;
# - killed while a round's tasks are queued, a second run runs those first
#   and plans the next round only then (nothing submitted twice); a third
#   run adds and runs nothing (twice = once); `campaign status` shows the
#   rounds.
# Usage: campaign_refine.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
R="$(realpath "$1")"
TMP="$(mktemp -d)"
RUNNER=""
cleanup() {
  [ -n "$RUNNER" ] && kill -9 "$RUNNER" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT

# config/campaigns/tiny-refine.toml: after the passes the error of mu_c is
# 0.026 at Q = 1 and 0.011 at Q = 2 (the runs are deterministic), so Q = 2
# is at the target 0.015 and Q = 1 needs seeds; the budget (7.2 CPU seconds)
# is a few of them, not the grid's CPU.
cp "$(cd "$(dirname "$0")/../.." && pwd)/config/campaigns/tiny-refine.toml" "$TMP/study.toml"
DB="$TMP/study.db"

# --- plan on an empty database ---------------------------------------------
"$R" campaign plan "$TMP/study.toml" --db "$DB" > "$TMP/plan0" 2>&1
check "plan: exits 0" test $? -eq 0
check "plan: the grid, 6 tasks to run" grep -q "^6 task(s) in the plan: 0 done, 6 to run" "$TMP/plan0"
check "plan: the refinement's target, window and budget" grep -qF \
  "refine: an error of mu_c of at most 0.015 per (Q, mu_p), fits over I in [0.01, 0.2], alpha 0.4 (Z: 0.5); a CPU budget of 0.002 CPU-hours for the refinement: 0 spent by its 0 task(s)" "$TMP/plan0"
check "plan: each curve not yet fittable" \
  test "$(grep -cE '^  Q = [12]: 0 point\(s\) in the I range, a fit needs 3: not yet fittable' "$TMP/plan0")" = 2
check "plan: the summary of the refinement" grep -qF \
  "refine: 0 of 2 curve(s) at the target (2 not yet fittable); the next round: 0 new task(s)" "$TMP/plan0"
check "plan: no database written" test ! -e "$DB"

# --- run, killed once the first round is queued -----------------------------
setsid "$R" campaign run "$TMP/study.toml" --db "$DB" --workers 1 > "$TMP/run1" 2>&1 &
RUNNER=$!
for _ in $(seq 1 6000); do
  n=$(sql "$DB" "select count(*) from tasks" 2>/dev/null || echo 0)
  [ "${n:-0}" -gt 6 ] && break
  kill -0 "$RUNNER" 2>/dev/null || break
  sleep 0.05
done
workers=$(pgrep -P "$RUNNER" | tr '\n' ' ')
kill -9 "$RUNNER" 2>/dev/null
wait "$RUNNER" 2>/dev/null
RUNNER=""
for _ in $(seq 1 200); do  # its worker got SIGTERM: it hands its task back and exits
  alive=0
  for w in $workers; do kill -0 "$w" 2>/dev/null && alive=1; done
  [ $alive = 0 ] && break
  sleep 0.05
done
k=$(($(sql "$DB" "select count(*) from tasks") - 6))
check "run: the grid's 6 tasks done before any refinement" \
  test "$(sql "$DB" "select count(*) from tasks where id <= 6 and state = 'done'")" = 6
check "run: a refine round queued new seeds ($k)" test "$k" -ge 1
check "run: the round planned from the refinement's own CPU (the grid's not counted)" grep -qF \
  "a CPU budget of 0.002 CPU-hours for the refinement: 0 spent by its $k task(s) (0 done, $k queued)" "$TMP/run1"
check "run: the round's error of mu_c at Q = 1, seeds planned" \
  grep -qE "^  Q = 1: error of mu_c 0\.0[0-9]+ now \(target 0\.015\), 0\.[0-9]+ predicted after: I = .* \+[0-9]+ seed\(s\)" "$TMP/run1"
check "run: Q = 2 at the target after the grid" \
  grep -qE "^  Q = 2: error of mu_c 0\.0[0-9]+ now \(target 0\.015\): reached" "$TMP/run1"
check "run: the new seeds are at Q = 1, seeds above 1, cold starts" \
  test "$(sql "$DB" "select count(*) from tasks where id > 6 and q = 1 and seed > 1 and parent_id is null")" = "$k"
check "kill: no task left running" \
  test "$(sql "$DB" "select count(*) from tasks where state = 'running'")" = 0

"$R" campaign status "$TMP/study.toml" --db "$DB" > "$TMP/status-mid" 2>&1
check "status: exits 0 with a round queued" test $? -eq 0
check "status: the grid done" grep -qE "^all +\[#+\] +6/6 +done" "$TMP/status-mid"
check "status: the round's tasks" grep -qE "refinement: .* spent by its $k task\(s\) \([0-9]+ done, [0-9]+ queued\)" "$TMP/status-mid"
check "status: no next round while they are queued" \
  grep -q "a round's tasks are queued or running: the next round is planned once they are done" "$TMP/status-mid"
check "status: the curves' errors" grep -qE "^  Q = 1: error of mu_c .* now \(target 0\.015\): above it" "$TMP/status-mid"

# --- run again: the queued round first, then the next rounds ----------------
"$R" campaign run "$TMP/study.toml" --db "$DB" --workers 1 > "$TMP/run2" 2>&1
check "resume: exits 0" test $? -eq 0
check "resume: the passes add nothing" grep -q "campaign 'tiny-refine': 0 task(s) added" "$TMP/run2"
first=$(grep -A2 -m1 "^campaign run: refine round 1$" "$TMP/run2" | grep "^refine: an error")
check "resume: the killed round's $k task(s) all done before the next round is planned" \
  grep -qF "spent by its $k task(s) ($k done)" <<< "$first"
check "resume: the rounds end at the target or at the budget" \
  grep -qE "^refine: .*(every curve at the target: the refinement is done|the budget is spent \(.* of 0.002 CPU-hours\): no more rounds|no seed fits the budget left)" "$TMP/run2"
check "resume: every task done" \
  test "$(sql "$DB" "select count(*) from tasks where state != 'done'")" = 0
check "resume: no (Q, I, seed) twice" \
  test "$(sql "$DB" "select count(*) from (select q, inertial, seed from tasks group by 1, 2, 3 having count(*) > 1)")" = 0
total=$(sql "$DB" "select count(*) from tasks")
attempts=$(sql "$DB" "select count(*) from attempts")

"$R" campaign run "$TMP/study.toml" --db "$DB" --workers 1 > "$TMP/run3" 2>&1
check "twice = once: a third run exits 0" test $? -eq 0
check "twice = once: it adds no task" test "$(sql "$DB" "select count(*) from tasks")" = "$total"
check "twice = once: it runs nothing" test "$(sql "$DB" "select count(*) from attempts")" = "$attempts"

"$R" campaign plan "$TMP/study.toml" --db "$DB" > "$TMP/plan1" 2>&1
check "plan after: the grid done" grep -q "^6 task(s) in the plan: 6 done, 0 to run" "$TMP/plan1"
check "plan after: each curve's error of mu_c" \
  test "$(grep -cE '^  Q = [12]: error of mu_c 0\.[0-9]+ now \(target 0\.015\)' "$TMP/plan1")" = 2
check "plan after: the refinement's tasks counted" \
  grep -qF "by its $((total - 6)) task(s) ($((total - 6)) done)" "$TMP/plan1"
check "plan after: no round left to run" \
  grep -qE "^refine: [0-2] of 2 curve\(s\) at the target; (the budget is spent|every curve at the target|no seed fits)" "$TMP/plan1"

# --- a curve per (Q, mu_p): the frictional runs refined on their own -------
sed -e 's/^q = \[1, 2\]/q = [1]/' -e 's/^warm-start = true/warm-start = true\nfriction = [0.4]/' \
  -e 's/^cpu-budget-hours = 0.002/cpu-budget-hours = 0.0005/' "$TMP/study.toml" > "$TMP/friction.toml"
"$R" campaign plan "$TMP/friction.toml" --db "$TMP/f.db" > "$TMP/fplan" 2>&1
check "friction: plan names the curve by Q and mu_p" \
  grep -q "^  Q = 1, mu_p = 0.4: 0 point(s) in the I range, a fit needs 3: not yet fittable" "$TMP/fplan"
"$R" campaign run "$TMP/friction.toml" --db "$TMP/f.db" --workers 1 > "$TMP/frun" 2>&1
check "friction: run exits 0" test $? -eq 0
check "friction: the curve of mu_p = 0.4 fitted and refined" \
  grep -qE "^  Q = 1, mu_p = 0.4: error of mu_c 0\.[0-9]+ now \(target 0\.015\), .* predicted after: I = " "$TMP/frun"
check "friction: the new seeds keep mu_p = 0.4" \
  test "$(sql "$TMP/f.db" "select count(*) from tasks where id > 3 and json_extract(params_json, '$.friction') = 0.4 and seed > 1")" -ge 1
check "friction: the new seeds are all of mu_p = 0.4" \
  test "$(sql "$TMP/f.db" "select count(*) from tasks where coalesce(json_extract(params_json, '$.friction'), 0) != 0.4")" = 0

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
