#!/usr/bin/env bash
# Integration test of the failure handling (issue 13): odd flags refused at
# the boundary with the value and the allowed range, a database locked by
# another process longer than SQLite's busy timeout, a task whose worker is
# killed on every attempt.
# Usage: reliability.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
TMP="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$TMP"' EXIT
cd "$TMP"

# --- odd flags: exit 2, the value and the allowed range in the message -----
"$RODFLOW" submit --db q.db --q 1 --inertial 0.1 --particles 100 --strain-equilibrate 0.05 \
  --strain-average 0.05 > /dev/null
odd() {  # odd NAME EXPECTED_TEXT ARGS...
  local name="$1" text="$2"; shift 2
  "$RODFLOW" "$@" > odd.out 2>&1
  local rc=$?
  check "$name: exit 2 (got $rc)" test $rc -eq 2
  check "$name: message '$text'" grep -qF -- "$text" odd.out
}
odd "run --seed -1" "'-1' is not allowed: an integer in [0, 9223372036854775807]" run --seed -1
odd "run --particles -5" "'-5' is not allowed: an integer in [2, 10000000]" run --particles -5
odd "run --skin nan" "'nan' is not allowed: a finite number" run --skin nan
odd "worker --checkpoint-minutes nan" "'nan' is not allowed: a finite number in (0, 525600]" \
  worker --db q.db --checkpoint-minutes nan
odd "worker --heartbeat-seconds nan" "'nan' is not allowed: a finite number in (0, 86400]" \
  worker --db q.db --heartbeat-seconds nan
odd "worker --workdir ''" "an empty name is not allowed" worker --db q.db --workdir ""
odd "worker --max-tasks -1" "'-1' is not allowed: an integer in [0, 1000000000]" \
  worker --db q.db --max-tasks -1
odd "submit --db ''" "--db: an empty name is not allowed" submit --db "" --q 1
odd "aggregate --alpha inf" "'inf' is not allowed: a finite number in (0, 5]" \
  aggregate --db q.db --alpha inf
odd "unknown subcommand" "unknown subcommand 'frobnicate'; the subcommands are: run, submit" frobnicate
odd "no subcommand" "a subcommand is required"
printf 'q = 2\n\0\1binary' > binary.toml
odd "binary config" "is not a text file (a NUL byte at offset 6)" run --config binary.toml
check "no range prints 300 digits" bash -c "! grep -qE '[0-9]{40}' odd.out"
check "odd flags wrote nothing" test "$(sql q.db "select count(*) from tasks")" = 1

# --- a database locked longer than the busy timeout (10 s) -----------------
# Another process holds an exclusive transaction for 14 s; the worker waits
# with backoff and runs the task when the lock goes.
/usr/bin/python3 - q.db <<'PY' &
import sqlite3, sys, time
con = sqlite3.connect(sys.argv[1], isolation_level=None)
con.execute("BEGIN EXCLUSIVE")
open("locked", "w").close()
time.sleep(14)
con.execute("COMMIT")
PY
holder=$!
for _ in $(seq 100); do [ -f locked ] && break; sleep 0.1; done
start=$(date +%s)
"$RODFLOW" worker --db q.db --workdir w --until-empty --quiet --db-wait-seconds 120
rc=$?
wait $holder
check "locked: worker exits 0 after the lock (got $rc)" test $rc -eq 0
check "locked: it waited for the lock" test $(( $(date +%s) - start )) -ge 10
check "locked: task done" test "$(sql q.db "select state from tasks where id = 1")" = done
check "locked: the wait is logged" grep -rq "locked by another process; retrying" w/logs

# A limit shorter than the lock: a clean error naming the wait, no result lost.
"$RODFLOW" submit --db q.db --q 1 --inertial 0.1 --seeds 2 --particles 100 \
  --strain-equilibrate 0.05 --strain-average 0.05 > /dev/null
rm -f locked
/usr/bin/python3 - q.db <<'PY' &
import sqlite3, sys, time
con = sqlite3.connect(sys.argv[1], isolation_level=None)
con.execute("BEGIN EXCLUSIVE")
open("locked", "w").close()
time.sleep(13)
con.execute("COMMIT")
PY
holder=$!
for _ in $(seq 100); do [ -f locked ] && break; sleep 0.1; done
"$RODFLOW" worker --db q.db --workdir w --until-empty --quiet --db-wait-seconds 1 2> short.err
rc=$?
wait $holder
check "locked, short limit: exit 1 (got $rc)" test $rc -eq 1
check "locked, short limit: message names the wait" grep -qE "gave up (opening the database|claiming a task) after waiting [0-9]+ s \(--db-wait-seconds 1\)" short.err
check "locked, short limit: task still queued" test "$(sql q.db "select state from tasks where seed = 2")" = queued

# --- a task whose worker dies on every attempt ------------------------------
"$RODFLOW" submit --db crash.db --q 1 --inertial 0.1 --particles 400 --strain-equilibrate 50 \
  --strain-average 5 > /dev/null
for attempt in 1 2; do
  "$RODFLOW" worker --db crash.db --workdir wc --until-empty --quiet --max-attempts 2 & w=$!
  for _ in $(seq 100); do
    [ "$(sql crash.db "select state from tasks where id = 1")" = running ] && break
    sleep 0.05
  done
  sleep 0.5
  kill -9 $w
  wait $w 2>/dev/null
done
check "crash loop: two attempts spent" test "$(sql crash.db "select attempts from tasks where id = 1")" = 2
"$RODFLOW" worker --db crash.db --workdir wc --until-empty --quiet --max-attempts 2
rc=$?
check "crash loop: the next worker stops, queue empty (rc $rc)" test $rc -eq 0
check "crash loop: task failed" test "$(sql crash.db "select state from tasks where id = 1")" = failed
check "crash loop: reason says the worker died" \
  grep -q "worker died 2 time(s)" <(sql crash.db "select last_error from tasks where id = 1")
check "crash loop: the last log lines are in the reason" \
  grep -q "last log lines" <(sql crash.db "select last_error from tasks where id = 1")
check "crash loop: both attempts marked lost" test \
  "$(sql crash.db "select count(*) from attempts where task_id = 1 and outcome = 'lost'")" = 2

echo "$pass passed, $fails failed"
test $fails -eq 0
