#!/usr/bin/env bash
# Integration tests of the job service: the real executable against real
# SQLite files in a temporary directory.
# Usage: job_service.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
TMP="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$TMP"' EXIT
cd "$TMP"
# The physics columns of the results, every digit (not the timings).
physics() {
  sql "$1" "select task_id, printf('%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g', mu, mu_err, n1, n1_err, n2, n2_err, phi, phi_err, z, z_err, z_nr, z_nr_err, theta_av, s, strain_averaged, samples) from results order by task_id"
}

SMALL=(--particles 150 --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02)

# --- a sweep run by two workers at once: every task done exactly once ------
"$RODFLOW" submit --db sweep.db --q 1,1.5 --inertial 0.1,0.05 --seeds 1,2 "${SMALL[@]}" > submit.out
check "sweep: 8 tasks added" grep -q "8 task(s) added" submit.out
"$RODFLOW" worker --db sweep.db --workdir sweep --until-empty --quiet & w1=$!
"$RODFLOW" worker --db sweep.db --workdir sweep --until-empty --quiet & w2=$!
wait $w1; rc1=$?
wait $w2; rc2=$?
check "sweep: workers exit 0 ($rc1, $rc2)" test $rc1 -eq 0 -a $rc2 -eq 0
check "sweep: all 8 done" test "$(sql sweep.db "select count(*) from tasks where state='done'")" = 8
check "sweep: 8 results" test "$(sql sweep.db "select count(*) from results")" = 8
check "sweep: one attempt per task" test \
  "$(sql sweep.db "select count(*) from attempts where outcome='done'")" = 8
check "sweep: both workers worked" test \
  "$(sql sweep.db "select count(distinct owner) from attempts")" = 2
check "sweep: a log file per worker" test "$(ls sweep/logs/*.log | wc -l)" = 2
"$RODFLOW" results --db sweep.db --format csv > results.csv
check "results csv: 8 rows + header" test "$(wc -l < results.csv)" = 9
"$RODFLOW" results --db sweep.db --q 1.5 --format json > q15.json
check "results filter by Q" test "$(grep -c '"task_id"' q15.json)" = 4
out_h5="$(ls sweep/task-*/output.h5 | head -1)"
check "per-task HDF5 output exists" test -s "$out_h5"
if command -v h5dump > /dev/null; then
  h5dump -H "$out_h5" > h5.out 2>&1
  check "output.h5 readable by h5dump" grep -q 'DATASET "mu"' h5.out
  check "output.h5 has units" grep -q 'ATTRIBUTE "units"' h5.out
  check "output.h5 has the final configuration" grep -q 'DATASET "positions"' h5.out
fi
"$RODFLOW" status --db sweep.db > status.out
check "status counts" grep -q "done 8" status.out

# --- duplicate and bad submissions ----------------------------------------
"$RODFLOW" submit --db sweep.db --q 1,1.5 --inertial 0.1,0.05 --seeds 1,2 "${SMALL[@]}" > dup.out
check "duplicates add nothing" grep -q "0 task(s) added, 8 already present" dup.out
before="$(sql sweep.db "select count(*) from tasks")"
bad() {  # bad NAME TEXT ARGS...
  local name="$1" text="$2"; shift 2
  "$RODFLOW" submit --db sweep.db "$@" > bad.out 2> bad.err
  local rc=$?
  check "$name: rejected (rc $rc)" test $rc -ne 0
  check "$name: message" grep -q -- "$text" bad.err
  check "$name: nothing written" test "$(sql sweep.db "select count(*) from tasks")" = "$before"
}
bad "Q < 1" "aspect ratio q = 0.5" --q 1,0.5 --inertial 0.1
bad "unknown option" "no-such-option" --q 1 --no-such-option 3
bad "empty Q list" "empty list" --q "" --inertial 0.1
bad "I <= 0" "inertial number I = 0" --q 1 --inertial 0.1,0

# --- kill -9 twice and resume: bit-identical to an uninterrupted run --------
LONG=(--q 1 --inertial 0.1 --seeds 7 --particles 300 --strain-equilibrate 1 --strain-average 12
      --sample-strain 0.02)
"$RODFLOW" submit --db ref.db "${LONG[@]}" > /dev/null
"$RODFLOW" worker --db ref.db --workdir ref --until-empty --quiet
"$RODFLOW" submit --db kill.db "${LONG[@]}" > /dev/null
kills=0
for delay in 1.0 1.5; do  # well inside the ~6 s the task takes on one idle core
  "$RODFLOW" worker --db kill.db --workdir kill --until-empty --quiet \
    --checkpoint-minutes 0.005 & w=$!
  sleep "$delay"
  if kill -9 $w 2>/dev/null; then kills=$((kills + 1)); fi
  wait $w 2>/dev/null
done
check "kill: worker was killed mid-run ($kills times)" test $kills -ge 1
check "kill: task not done after the kills" test \
  "$(sql kill.db "select state from tasks where id=1")" != done
# Corrupt the newest checkpoint: the resume falls back to the previous one.
if [ -f kill/task-1/checkpoint.h5 ]; then
  size=$(stat -c %s kill/task-1/checkpoint.h5)
  head -c $((size / 2)) /dev/urandom | dd of=kill/task-1/checkpoint.h5 bs=1 \
    seek=$((size / 4)) conv=notrunc 2>/dev/null
  corrupted=1
fi
"$RODFLOW" worker --db kill.db --workdir kill --until-empty --quiet
check "kill: done after resume" test "$(sql kill.db "select state from tasks where id=1")" = done
check "kill: resumed from a checkpoint" test \
  "$(sql kill.db "select max(resumed_from_step) from attempts where task_id=1")" -gt 0
if [ "${corrupted:-0}" = 1 ]; then
  check "kill: corrupted checkpoint detected" grep -qE "checksum|cannot" kill/logs/*.log
  check "kill: fell back to the previous checkpoint" grep -q "resumed from kill/task-1/checkpoint.prev.h5" kill/logs/*.log
fi
check "kill: results bit-identical to the uninterrupted run" \
  diff <(physics ref.db) <(physics kill.db)

# --- SIGTERM: checkpoint, hand back without spending an attempt -------------
"$RODFLOW" submit --db term.db "${LONG[@]}" > /dev/null
"$RODFLOW" worker --db term.db --workdir term --until-empty --quiet & w=$!
sleep 2
kill -TERM $w
wait $w
rc=$?
check "term: exit code 143 (got $rc)" test $rc -eq 143
check "term: task queued again" test "$(sql term.db "select state from tasks where id=1")" = queued
check "term: no attempt spent" test "$(sql term.db "select attempts from tasks where id=1")" = 0
check "term: attempt released" test \
  "$(sql term.db "select outcome from attempts where task_id=1")" = released
# The CPU the first attempt recorded beside its checkpoint ("STEP CPU").
cpu_before=$(awk '{print $2}' term/task-1/checkpoint.cpu 2>/dev/null)
check "term: the hand-back recorded its CPU ($cpu_before s)" \
  awk -v c="${cpu_before:-0}" 'BEGIN {exit !(c > 0)}'
"$RODFLOW" worker --db term.db --workdir term --until-empty --quiet
check "term: results bit-identical after the hand-back" diff <(physics ref.db) <(physics term.db)
# The CPU of a handed-back task counts both attempts (checkpoint.cpu): more
# than the first attempt's, and not twice the uninterrupted run's. (A ratio
# to the uninterrupted run as the lower bound was flaky on a loaded machine:
# CPU per step varies by 20 % between runs there.)
cpu_total="$(sql term.db "select cpu_seconds from results")"
check "term: CPU of both attempts counted ($cpu_total s > $cpu_before s of the first)" \
  awk -v a="$cpu_total" -v c="${cpu_before:-0}" 'BEGIN {exit !(a > c && c > 0)}'
cpu_ratio=$(awk -v a="$cpu_total" \
  -v b="$(sql ref.db "select cpu_seconds from results")" 'BEGIN {printf "%.3f", a / b}')
check "term: CPU not counted twice ($cpu_ratio of the uninterrupted run)" \
  awk -v r="$cpu_ratio" 'BEGIN {exit !(r < 1.6)}'
check "term: CPU not estimated" test \
  "$(sql term.db "select count(*) from results where extra_json like '%cpu_seconds_estimated%'")" = 0

# --- a short lease and a slow task: heartbeats keep the lease ---------------
# Chunks of the run are sized by wall time (a quarter heartbeat at most), so
# the lease (1 s) never expires under the live task although 2000 steps of
# these 3000 rods take several leases. A second worker polls every 0.05 s and
# would take the task over at the first expiry. (A 0.5 s lease failed about
# once in ten runs on a loaded 2-core VM, though the heartbeats came at most
# 0.15 s apart in 5 measured runs: something stalled the worker for about
# 0.4 s, a slow SQLite commit or fsync most likely, not caught in the act.
# 1 s leaves 0.9 s of slack.)
"$RODFLOW" submit --db lease.db --q 2 --inertial 0.1 --particles 3000 --dt-fraction 0.05 \
  --strain-equilibrate 0.02 --strain-average 0.03 --sample-strain 0.01 > /dev/null
# Both workers log every heartbeat (no --quiet), to show the gap if it fails.
"$RODFLOW" worker --db lease.db --workdir lease --until-empty --lease-seconds 1 \
  --heartbeat-seconds 0.1 2> lease_a.log & wa=$!
sleep 0.5
"$RODFLOW" worker --db lease.db --workdir lease --lease-seconds 1 \
  --heartbeat-seconds 0.1 --poll-seconds 0.05 2> lease_b.log & wb=$!
wait $wa; rca=$?
kill -TERM $wb; wait $wb
check "lease: first worker exits 0 (got $rca)" test $rca -eq 0
check "lease: task done" test "$(sql lease.db "select state from tasks where id=1")" = done
attempts="$(sql lease.db "select group_concat(outcome) from attempts where task_id=1")"
check "lease: one attempt, never reclaimed (got '$attempts')" test "$attempts" = done
if [ "$attempts" != done ]; then  # what the workers saw: their last lines before the takeover
  sql lease.db "select * from attempts where task_id=1"
  echo "--- first worker:"; grep -v "\] task 1: \[" lease_a.log | tail -n 5; tail -n 3 lease_a.log
  # The longest silence between two of its log lines (heartbeats every 0.1 s).
  awk '{split(substr($2, 1, length($2) - 1), t, ":"); s = t[1] * 3600 + t[2] * 60 + t[3]
        if (NR > 1 && s - p > g) {g = s - p; at = $0}; p = s}
       END {printf "longest gap %.3f s, before: %s\n", g, at}' lease_a.log
  echo "--- second worker:"; tail -n 5 lease_b.log
fi
check "lease: the task outlived several leases (more than 2.5 s)" test \
  "$(sql lease.db "select wall_seconds > 2.5 from results where task_id=1")" = 1
"$RODFLOW" worker --db lease.db --workdir lease --lease-seconds 1 --heartbeat-seconds 0.6 \
  > /dev/null 2> lease.err
check "lease: heartbeat longer than half the lease refused (exit 2)" test $? -eq 2
check "lease: message names both values" grep -q "heartbeat-seconds = 0.6.*lease-seconds = 1" lease.err

# --- a failing task fails at once with its reason --------------------------
"$RODFLOW" submit --db fail.db --q 1 --inertial 0.1 --particles 150 --dt-fraction 0.25 \
  --pressure 0.5 --strain-equilibrate 0.5 --strain-average 0.5 > /dev/null
"$RODFLOW" worker --db fail.db --workdir fail --until-empty --quiet
check "blow-up: task failed" test "$(sql fail.db "select state from tasks where id=1")" = failed
check "blow-up: one attempt" test "$(sql fail.db "select attempts from tasks where id=1")" = 1
check "blow-up: reason recorded" grep -q "numerical blow-up" <(sql fail.db "select last_error from tasks")
check "blow-up: no result" test "$(sql fail.db "select count(*) from results")" = 0
"$RODFLOW" status --db fail.db > fstatus.out
check "status shows the failure" grep -q "numerical blow-up" fstatus.out

# --- warm start chain -------------------------------------------------------
"$RODFLOW" submit --db warm.db --q 1 --inertial 0.05,0.1 --seeds 1 "${SMALL[@]}" --warm-start > warm.out
check "warm: chain recorded" test "$(sql warm.db "select parent_id from tasks where id=2")" = 1
check "warm: highest I first" test "$(sql warm.db "select inertial from tasks where id=1")" = 0.1
"$RODFLOW" worker --db warm.db --workdir warm --until-empty --quiet
check "warm: both done" test "$(sql warm.db "select count(*) from tasks where state='done'")" = 2
check "warm: child started from the parent" grep -q "warm-started from the final state of task 1" warm/logs/*.log
# The chained tasks' own strain cap (automatic stopping): the head keeps --strain-max.
"$RODFLOW" submit --db warmmax.db --q 2 --inertial 0.1,0.05,0.02 --seeds 1 "${SMALL[@]}" --warm-start \
  --target-error 0.01 --strain-max 120 --strain-max-warm 40 > /dev/null
check "warm: --strain-max-warm caps the chained tasks only" test \
  "$(sql warmmax.db "select group_concat(json_extract(params_json, '$.strain_max')) from tasks")" = 120,40,40
"$RODFLOW" submit --db warmmax.db --q 2 --inertial 0.1 "${SMALL[@]}" --target-error 0.01 \
  --strain-max-warm 40 2> warmmax.err > /dev/null
check "warm: --strain-max-warm without --warm-start refused (exit 2)" test $? -eq 2
check "warm: ... naming the value" grep -q "strain-max-warm = 40 needs --warm-start" warmmax.err
"$RODFLOW" submit --db warmmax.db --q 2 --inertial 0.1,0.05 "${SMALL[@]}" --warm-start \
  --target-error 0.01 --strain-max-warm 0.1 2> warmmax.err > /dev/null
check "warm: --strain-max-warm below --strain-average refused (exit 2)" test $? -eq 2
check "warm: ... naming both values" grep -q "strain-max-warm = 0.1: must be >= --strain-average (0.3)" warmmax.err

# --- cancel and retry -------------------------------------------------------
"$RODFLOW" submit --db cancel.db --q 1 --inertial 0.1,0.05 "${SMALL[@]}" > /dev/null
"$RODFLOW" cancel --db cancel.db 2 > cancel.out
check "cancel by id" test "$(sql cancel.db "select state from tasks where id=2")" = cancelled
"$RODFLOW" retry --db cancel.db --state cancelled > /dev/null
check "retry by filter" test "$(sql cancel.db "select state from tasks where id=2")" = queued

# --- friction's results columns ----------------------------------------------
# A frictional task fills sliding_fraction and mobilisation, which export and
# import carry; a frictionless task leaves them NULL, and an export of
# frictionless results alone has no such columns (as before friction existed).
"$RODFLOW" submit --db fric.db --q 1 --inertial 0.1 --seeds 1 "${SMALL[@]}" > /dev/null
"$RODFLOW" worker --db fric.db --workdir fric --until-empty --quiet
"$RODFLOW" export-results --db fric.db --out plain.csv > /dev/null
check "friction: a frictionless export has no sliding_fraction column" \
  bash -c "! head -1 plain.csv | grep -q sliding_fraction"
"$RODFLOW" submit --db fric.db --q 1 --inertial 0.1 --seeds 1 --friction 0.5 "${SMALL[@]}" > /dev/null
"$RODFLOW" worker --db fric.db --workdir fric --until-empty --quiet
check "friction: the frictional task's fractions lie in (0, 1], mobilisation >= sliding" test \
  "$(sql fric.db "select count(*) from results r join tasks t on t.id = r.task_id where t.params_json like '%friction%' and sliding_fraction >= 0 and mobilisation > 0 and mobilisation <= 1 and mobilisation >= sliding_fraction")" = 1
check "friction: the frictionless task's are NULL" test \
  "$(sql fric.db "select count(*) from results r join tasks t on t.id = r.task_id where t.params_json not like '%friction%' and sliding_fraction is null and mobilisation is null")" = 1
"$RODFLOW" export-results --db fric.db --out fric.csv > /dev/null
check "friction: the export has the columns" bash -c "head -1 fric.csv | grep -q 'mobilisation,mobilisation_err'"
"$RODFLOW" import-results --db fric2.db fric.csv > /dev/null
same="select group_concat(h || ' ' || quote(f) || ' ' || quote(e), ';') from (select t.params_hash h,
  r.sliding_fraction f, r.mobilisation_err e from results r join tasks t on t.id = r.task_id order by h)"
check "friction: imported as exported" test \
  "$(sql fric.db "$same")" = \
  "$(sql fric2.db "$same")"

echo "$pass passed, $fails failed"
test $fails -eq 0
