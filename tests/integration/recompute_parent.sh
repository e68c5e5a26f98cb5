#!/usr/bin/env bash
# A chain's child always starts from its parent's final state, never from a
# fresh packing (issue 28, floor 2c). Campaign A runs a three-task warm-start
# chain in one work directory. Campaign B imports A's first two results (as
# committed data arrive on a new machine: results, no final states), submits
# the same chain (the same hashes: two done, one queued) and runs it in an
# empty work directory: the worker recomputes task 2's final state, and
# before it task 1's (the chain up), says so, finds each recomputation's mu
# bit-identical to the record, and gives task 3 the result of campaign A,
# bit for bit. A kill during the recomputation resumes it from its
# checkpoint.
# Usage: recompute_parent.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
physics() {  # every digit of the physics columns of task $2
  sql "$1" "select printf('%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g', mu, mu_err, n1, n2, phi, z, s, samples) from results where task_id = $2"
}
CHAIN=(--q 1.05 --inertial 0.1,0.05,0.03 --seeds 1 --particles 150 --warm-start
       --strain-equilibrate 0.3 --strain-equilibrate-warm 0.2 --strain-average 0.3
       --sample-strain 0.02)

# Campaign A: the whole chain, each child from its parent's state on disk.
"$RODFLOW" submit --db a.db "${CHAIN[@]}" > /dev/null
"$RODFLOW" worker --db a.db --workdir wa --until-empty --quiet
check "A: the chain is done" test "$(sql a.db "select count(*) from tasks where state = 'done'")" = 3

# Campaign B: A's first two results only, as data.
cp a.db a2.db
sql a2.db "delete from results where task_id = 3; delete from attempts where task_id = 3; delete from tasks where id = 3"
"$RODFLOW" export-results --db a2.db --out two.csv > /dev/null
"$RODFLOW" import-results --db b.db two.csv > /dev/null
"$RODFLOW" submit --db b.db "${CHAIN[@]}" > /dev/null
check "B: two done, one queued" test "$(sql b.db "select group_concat(state) from (select state from tasks order by id)")" = "done,done,queued"
parent="$(sql b.db "select parent_id from tasks where params_hash = (select params_hash from tasks where id = 3)")"
check "B: the third task's parent is the second" test "$parent" = 2

# B's worker in an empty work directory: killed during the recomputation,
# then run again to the end.
"$RODFLOW" worker --db b.db --workdir wb --until-empty --quiet --checkpoint-minutes 0.002 \
  --lease-seconds 1 --heartbeat-seconds 0.2 &
pid=$!
for _ in $(seq 100); do
  [ -f wb/task-1/checkpoint.h5 ] && break
  sleep 0.1
done
kill -KILL "$pid"; wait "$pid" 2>/dev/null
check "the killed worker had begun recomputing task 1" test -f wb/task-1/checkpoint.h5
sleep 1.5  # the killed worker's lease runs out
"$RODFLOW" worker --db b.db --workdir wb --until-empty --quiet
log=$(cat wb/logs/*.log)
check "B: the third task is done" test "$(sql b.db "select state from tasks where id = 3")" = done
check "the log says task 2 is recomputed" grep -q "final state of parent task 2 is not in" <<< "$log"
check "and, before it, task 1 (the chain up)" grep -q "final state of parent task 1 is not in" <<< "$log"
check "the recomputation resumed from its checkpoint" grep -q "task 1: resumed from" <<< "$log"
check "task 2's recomputation is bit-identical to its record" \
  grep -q "parent task 2 recomputed: mu bit-identical" <<< "$log"
check "task 1's recomputation is bit-identical to its record" \
  grep -q "parent task 1 recomputed: mu bit-identical" <<< "$log"
check "no fresh packing" bash -c '! grep -qi "fresh packing" <<< "$1"' _ "$log"
check "the recomputed parents' results stay as imported" \
  test "$(physics b.db 2)" = "$(physics a.db 2)"
check "task 3 from recomputed parents equals task 3 of campaign A, bit for bit" \
  test "$(physics b.db 3)" = "$(physics a.db 3)"
check "only task 3 has a new attempt" \
  test "$(sql b.db "select count(distinct task_id) from attempts where task_id <> 3")" = 0

echo "$pass passed, $fails failed"
[ "$fails" = 0 ]
