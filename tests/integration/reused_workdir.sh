#!/usr/bin/env bash
# A work directory reused by a second campaign (another database: same task
# id, another seed) must never resume the first campaign's checkpoint. The
# second task sets the foreign checkpoints aside (FILE.task-HASH), warns, starts
# afresh, and its result equals a clean run of its own parameters, bit for bit.
# Usage: reused_workdir.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
physics() {  # every digit of the physics columns
  sql "$1" "select printf('%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g', mu, mu_err, n1, n2, phi, z, theta_av, s, samples) from results order by task_id"
}
SMALL=(--q 2 --inertial 0.1 --particles 150 --strain-equilibrate 0.2 --strain-average 0.3
       --sample-strain 0.02)

# Campaign A, seed 1, in workdir w: done, its final checkpoint stays in w/task-1.
"$RODFLOW" submit --db a.db "${SMALL[@]}" --seeds 1 > /dev/null
"$RODFLOW" worker --db a.db --workdir w --until-empty --quiet --checkpoint-minutes 0.002
check "A done" test "$(sql a.db "select state from tasks where id = 1")" = done
check "A left its checkpoint" test -f w/task-1/checkpoint.h5
check "A left its CPU record" test -f w/task-1/checkpoint.cpu
hash_a="$(sql a.db "select params_hash from tasks where id = 1")"

# Campaign B, seed 2, another database, the same workdir: task 1 again.
"$RODFLOW" submit --db b.db "${SMALL[@]}" --seeds 2 > /dev/null
"$RODFLOW" worker --db b.db --workdir w --until-empty --quiet; rc=$?
hash_b="$(sql b.db "select params_hash from tasks where id = 1")"
check "B: worker exit 0 ($rc)" test "$rc" -eq 0
check "B: done" test "$(sql b.db "select state from tasks where id = 1")" = done
check "B: warned, naming both hashes" grep -q \
  "belongs to another task: task hash $hash_a, this task's is $hash_b (seed: 1 in the file, 2 here)" \
  w/logs/*.log
check "B: A's checkpoint set aside, not overwritten" test -f "w/task-1/checkpoint.h5.task-$hash_a"
check "B: A's CPU record set aside" test -f w/task-1/checkpoint.cpu.foreign
check "B: output.h5 bound to B" sh -c "h5dump -a /params_hash w/task-1/output.h5 | grep -q $hash_b"

# A clean run of B's parameters.
"$RODFLOW" submit --db c.db "${SMALL[@]}" --seeds 2 > /dev/null
"$RODFLOW" worker --db c.db --workdir clean --until-empty --quiet
check "B equals a clean run of its parameters" test "$(physics b.db)" = "$(physics c.db)"
check "B differs from A" test "$(physics b.db)" != "$(physics a.db)"

# The set-aside file is still A's state, bound to A.
mv "w/task-1/checkpoint.h5.task-$hash_a" a-final.h5
check "set-aside file is A's" sh -c "h5dump -d /task/params_hash a-final.h5 | grep -q $hash_a"

echo "reused_workdir: $pass passed, $fails failed"
[ "$fails" -eq 0 ]
