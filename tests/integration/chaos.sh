#!/usr/bin/env bash
# Chaos test (label slow, issue 13): 6 workers on 24 small tasks (spheres and
# rods, warm-start chains), one random worker SIGKILLed every 0.2-0.6 s (40 in all) and
# replaced, until the queue is done; then every task is done exactly once
# (one 'done' attempt, one result) and every result is bit-identical to a
# calm run of the same tasks by one worker. About 3 minutes on 2 cores.
# Usage: chaos.sh path/to/rodflow [KILLS]
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
KILLS="${2:-40}"
TMP="$(mktemp -d)"
trap 'kill -9 $(jobs -p) 2>/dev/null; rm -rf "$TMP"' EXIT
cd "$TMP"
physics() {
  sql "$1" "select t.params_hash, printf('%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g', mu, mu_err, phi, phi_err, z, theta_av, s, samples) from results r join tasks t on t.id = r.task_id order by t.params_hash"
}
SWEEP=(--q 1,2 --inertial 0.1,0.05,0.025 --seeds 1,2,3,4 --particles 150 --strain-equilibrate 0.2
       --strain-average 1.5 --sample-strain 0.02 --warm-start --strain-equilibrate-warm 0.1)
for db in calm chaos; do "$RODFLOW" submit --db $db.db "${SWEEP[@]}" > /dev/null; done
"$RODFLOW" worker --db calm.db --workdir calm --until-empty --quiet

start_worker() {  # sets NEW_PID (no subshell: the worker stays our child)
  "$RODFLOW" worker --db chaos.db --workdir chaos --until-empty --quiet --checkpoint-minutes 0.003 \
    --lease-seconds 5 --heartbeat-seconds 1 --poll-seconds 0.1 --max-attempts 1000 \
    > /dev/null 2>&1 &
  NEW_PID=$!
}
pids=()
for _ in 1 2 3 4 5 6; do start_worker; pids+=("$NEW_PID"); done
kills=0
while [ "$(sql chaos.db "select count(*) from tasks where state != 'done'")" -gt 0 ]; do
  sleep "0.$((2 + RANDOM % 5))"
  if [ "$kills" -lt "$KILLS" ]; then
    k=$((RANDOM % ${#pids[@]}))
    if kill -9 "${pids[$k]}" 2>/dev/null; then kills=$((kills + 1)); fi
    wait "${pids[$k]}" 2>/dev/null
    start_worker
    pids[$k]=$NEW_PID
  fi
  # Workers that ran out of work exit; keep six while tasks wait for parents.
  for i in "${!pids[@]}"; do
    if ! kill -0 "${pids[$i]}" 2>/dev/null; then start_worker; pids[$i]=$NEW_PID; fi
  done
done
for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
check "chaos: $kills workers killed" test "$kills" -ge $((KILLS / 2))
check "chaos: every task done" test "$(sql chaos.db "select count(*) from tasks where state = 'done'")" = 24
check "chaos: one result per task" test "$(sql chaos.db "select count(*) from results")" = 24
check "chaos: exactly one 'done' attempt per task" test \
  "$(sql chaos.db "select count(*) from (select task_id from attempts where outcome = 'done' group by task_id having count(*) = 1)")" = 24
check "chaos: some tasks resumed from checkpoints" test \
  "$(sql chaos.db "select count(*) from attempts where resumed_from_step > 0")" -gt 0
check "chaos: results bit-identical to the calm run" diff <(physics calm.db) <(physics chaos.db)
echo "$kills kills, $(sql chaos.db "select count(*) from attempts") attempts"
echo "$pass passed, $fails failed"
test $fails -eq 0
