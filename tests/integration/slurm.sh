#!/usr/bin/env bash
# Integration test of the Slurm path against a real single-node Slurm
# (Debian's slurm-wlm and munge): the test starts munged (unless one runs),
# slurmctld and slurmd with a slurm.conf of its own in a temporary directory
# and stops exactly the daemons it started, by pid. A campaign of 8 tasks,
# one that blows up and a warm-start chain of two runs as an array with %2;
# one element is preempted mid-run and resumes from its checkpoint; the
# results are ingested twice and compared, bit for bit, with `rodflow worker`
# on the same tasks. Then config/campaigns/tiny.toml through `campaign run
# --slurm` (slurm submit and ingest), twice = once, against local workers,
# and config/campaigns/tiny-refine.toml's refine rounds through Slurm.
# Exit 77 (ctest SKIP_RETURN_CODE): Slurm cannot run here (not root, no packages).
# Usage: slurm.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"  # before the cd below: $0 may be relative
skip() { echo "SKIP: $*"; exit 77; }

[ "$(id -u)" -eq 0 ] || skip "a private Slurm needs root (SlurmUser=root, munged)"
for p in slurmctld slurmd munged sbatch squeue scontrol scancel sinfo python3 sqlite3; do
  command -v "$p" > /dev/null || skip "$p not installed (scripts/setup.sh installs slurm-wlm and munge)"
done
[ -r /etc/munge/munge.key ] || skip "no /etc/munge/munge.key (the munge package creates it)"

TMP="$(mktemp -d)"
D="$TMP/slurm"
mkdir -p "$D/state" "$D/spool" "$D/log"
started_munged=""
cleanup() {
  if [ -f "$D/ctld.pid" ]; then
    # Our jobs first, so that no job step outlives its daemons.
    scancel --full $(squeue -h -o %A 2>/dev/null | sort -u) 2>/dev/null
    for _ in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  local pids=""
  for f in "$D/d.pid" "$D/ctld.pid"; do
    [ -s "$f" ] && pids="$pids $(cat "$f")"
  done
  [ -n "$started_munged" ] && pids="$pids $started_munged"
  for p in $pids; do kill "$p" 2>/dev/null; done
  for p in $pids; do  # gone before their files are removed
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  done
  [ -n "${KEEP:-}" ] && { echo "kept $TMP"; return; }
  rm -rf "$TMP"
}
trap cleanup EXIT

# munged: reuse a running one, else start one and remember its pid.
mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null
if [ ! -S /run/munge/munge.socket.2 ]; then
  munged --force 2> "$D/log/munged.err" || skip "munged does not start: $(cat "$D/log/munged.err")"
  for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
  started_munged="$(cat /run/munge/munged.pid 2>/dev/null)"
fi

# Two free ports on loopback.
read -r P1 P2 < <(python3 -c 'import socket
s=[socket.socket() for _ in range(2)]
[x.bind(("127.0.0.1",0)) for x in s]
print(*[x.getsockname()[1] for x in s])')
HOST="$(hostname -s)"
cat > "$D/slurm.conf" <<CONF
ClusterName=rodflowtest
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/ctld.pid
SlurmdPidFile=$D/d.pid
SlurmctldLogFile=$D/log/ctld.log
SlurmdLogFile=$D/log/d.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldPort=$P1
SlurmdPort=$P2
NodeName=$HOST CPUs=$(nproc) RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$D/slurm.conf"
slurmctld || skip "slurmctld does not start: $(tail -3 "$D/log/ctld.log" 2>/dev/null)"
slurmd || skip "slurmd does not start: $(tail -3 "$D/log/d.log" 2>/dev/null)"
for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 0.2; done
sinfo -h -o %T | grep -q idle || skip "the node does not come up idle: $(sinfo 2>&1 | tail -2)"

cd "$TMP"
physics() {
  sql "$1" "select task_id, printf('%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g|%.17g', mu, mu_err, n1, n1_err, n2, n2_err, phi, phi_err, z, z_err, z_nr, z_nr_err, theta_av, s, strain_averaged, samples), steps, stop_reason, extra_json from results order by task_id"
}
wait_for() {  # wait_for SECONDS COMMAND...: true once COMMAND succeeds
  local end=$((SECONDS + $1)); shift
  while [ $SECONDS -lt $end ]; do "$@" && return 0; sleep 0.2; done
  return 1
}

# The same 11 tasks in two databases: task 1 long enough to be preempted,
# 7 small ones, one that blows up, and a warm-start chain of two (tasks 10
# and 11, one element).
SMALL=(--particles 150 --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02)
make_db() {
  "$RODFLOW" submit --db "$1" --q 1 --inertial 0.1 --seeds 7 --particles 300 \
    --strain-equilibrate 1 --strain-average 14 --sample-strain 0.02 > /dev/null
  "$RODFLOW" submit --db "$1" --q 1,2 --inertial 0.1,0.05 --seeds 1 "${SMALL[@]}" > /dev/null
  "$RODFLOW" submit --db "$1" --q 2 --inertial 0.1,0.05 --seeds 2 "${SMALL[@]}" > /dev/null
  "$RODFLOW" submit --db "$1" --q 1 --inertial 0.05 --seeds 2 "${SMALL[@]}" > /dev/null
  "$RODFLOW" submit --db "$1" --q 1 --inertial 0.1 --particles 150 --dt-fraction 0.25 \
    --pressure 0.5 --strain-equilibrate 0.5 --strain-average 0.5 > /dev/null
  "$RODFLOW" submit --db "$1" --q 1 --inertial 0.1,0.05 --seeds 3 "${SMALL[@]}" \
    --strain-equilibrate-warm 0.1 --warm-start > /dev/null
}
make_db c.db
make_db w.db
check "11 tasks" test "$(sql c.db "select count(*) from tasks")" = 11

# --- dry run: scripts printed, split at the array size, nothing written -----
echo "[${SECONDS} s] dry run"
"$RODFLOW" slurm submit --db c.db --dir camp --max-parallel 2 --max-array-size 4 --dry-run > dry.out
check "dry run: 3 arrays of at most 4 (10 elements)" test "$(grep -c '^#SBATCH --array=0-' dry.out)" = 3
check "dry run: the chain in one element" grep -q "^# element 1: task 10 task 11" dry.out
check "dry run: %2" grep -q -- '--array=0-3%2' dry.out
check "dry run: later arrays wait for the one before" grep -q -- '--dependency=afterany:' dry.out
check "dry run: requeue and walltime signal" grep -q -- '--signal=B:USR1@' dry.out
check "dry run: nothing written" test ! -e camp
check "dry run: tasks still queued" test "$(sql c.db "select count(*) from tasks where state='queued'")" = 11
"$RODFLOW" slurm submit --db c.db --dir camp --max-parallel=-1 > /dev/null 2> bad.err
check "bad --max-parallel: exit 2" test $? -eq 2
check "bad --max-parallel: message" grep -qF "'-1' is not allowed: an integer in [0, 1000000]" bad.err

# --- submit --------------------------------------------------------------
echo "[${SECONDS} s] submit ---"
"$RODFLOW" slurm submit --db c.db --dir camp --max-parallel 2 --checkpoint-minutes 0.05 \
  --heartbeat-seconds 0.5 --sbatch-arg=--job-name=rodflowtest > submit.out 2>&1
check "submit exits 0" test $? -eq 0
JOB="$(cat camp/arrays/0.job 2>/dev/null)"
check "array job id recorded" test -n "$JOB"
check "job id and index per task in the database" test \
  "$(sql c.db "select count(*) from tasks where slurm_job = '$JOB' and slurm_index = min(id, 10) - 1")" = 11
check "tasks held by Slurm" test "$(sql c.db "select count(*) from tasks where state='running'")" = 11
check "a directory per task with its hash" test \
  "$(grep -l '"hash"' camp/tasks/task-*/task.json | wc -l)" = 11
"$RODFLOW" worker --db c.db --workdir stray --until-empty --quiet
check "a worker takes none of the Slurm tasks" test ! -d stray/task-1

# --- preempt element 0 mid-run: it checkpoints, requeues itself, resumes ---
echo "[${SECONDS} s] preempt element 0"
# Mid-average: the accumulators, histograms and series resume too.
wait_for 60 grep -qs '"detail": "\[average\]' camp/tasks/task-1/state.json
echo "[${SECONDS} s] task 1 averaging"
# Once: the element requeues itself at once, and scancel then retries for a
# minute and more on "Job can not be altered now" although the signal went
# through; the element's log below says whether it did.
timeout 3 scancel --signal=USR1 --batch "${JOB}_0" 2> /dev/null
echo "[${SECONDS} s] USR1 sent"
check "preempted element requeued" wait_for 30 grep -q "requeued job" camp/logs/0-0.log
# Slurm holds a requeued job for a while (BeginTime): release it now.
wait_for 30 bash -c "squeue -h -r -j $JOB -o '%i %T' | grep -q '^${JOB}_0 PENDING'"
"$RODFLOW" slurm status --dir camp > status_mid.out
check "status: the requeued element is pending" grep -q "task 1 .*pending.*requeued" status_mid.out
scontrol update JobId="${JOB}_0" StartTime=now > /dev/null 2>&1
echo "[${SECONDS} s] requeued element released"

# --- all elements finish --------------------------------------------------
echo "[${SECONDS} s] all elements finish"
check "all elements finish" wait_for 150 bash -c "[ -z \"\$(squeue -h -j $JOB 2>/dev/null)\" ]"
check "element 0 resumed from its checkpoint" grep -q "task 1: resumed from .*checkpoint.h5 at step" \
  camp/logs/0-0.log
check "element 0 restarted once" grep -q '"restarts": 1' camp/tasks/task-1/result.json
"$RODFLOW" slurm status --dir camp > status.out
check "status: 10 done, 1 failed" grep -q "done 10 .* failed 1" status.out
check "the chain's second task warm-started from the first" \
  grep -q "task 11: warm-started from the final state of task 10" camp/logs/0-9.log
check "status: the failing element's reason" grep -q "task 9 .*failed: numerical blow-up" status.out

# --- ingest: a truncated result is refused; twice = once -----------------
echo "[${SECONDS} s] ingest"
cp camp/tasks/task-3/result.json good.json
head -c 300 good.json > camp/tasks/task-3/result.json
"$RODFLOW" ingest --db c.db --dir camp > ingest1.out
check "ingest: 9 loaded, 1 corrupt, 1 failed" grep -q "9 loaded, 0 already in the database, 1 failed, 0 missing, 1 corrupt" ingest1.out
check "ingest: the truncated result named" grep -q "task-3/result.json.*truncated" ingest1.out
check "ingest: the truncated task not loaded" test \
  "$(sql c.db "select state from tasks where id=3")" = running
check "ingest: the failure with its reason" grep -q "slurm element ${JOB}_8: numerical blow-up" \
  <(sql c.db "select last_error from tasks where id=9 and state='failed'")
cp good.json camp/tasks/task-3/result.json
"$RODFLOW" ingest --db c.db --dir camp > ingest2.out
check "ingest: the restored result loaded" grep -q "1 loaded, 9 already" ingest2.out
sql c.db .dump > dump1
"$RODFLOW" ingest --db c.db --dir camp > ingest3.out
sql c.db .dump > dump2
check "ingest twice changes nothing" cmp -s dump1 dump2
check "ingest: 10 done" test "$(sql c.db "select count(*) from tasks where state='done'")" = 10
"$RODFLOW" status --db c.db > dbstatus.out
check "status --db shows the element's failure" grep -q "failed 9 .*slurm element.*numerical blow-up" dbstatus.out

# An altered result (bad checksum) and another task's result are refused.
sed 's/"value.mu": 0/"value.mu": 1/' good.json > camp/tasks/task-3/result.json
"$RODFLOW" ingest --db c.db --dir camp > ingest4.out
check "ingest: an altered result refused" grep -q "task-3/result.json: checksum .* altered" ingest4.out
cp camp/tasks/task-4/result.json camp/tasks/task-3/result.json
"$RODFLOW" ingest --db c.db --dir camp > ingest5.out
check "ingest: another task's result refused" grep -q "task-3/result.json is for task 4 with hash" ingest5.out
cp good.json camp/tasks/task-3/result.json
sql c.db .dump > dump3
check "refused results changed nothing" cmp -s dump1 dump3

# --- the same tasks through `rodflow worker`: the same bits ----------------
echo "[${SECONDS} s] the same tasks through"
"$RODFLOW" worker --db w.db --workdir work --until-empty --quiet
check "worker: 10 done" test "$(sql w.db "select count(*) from tasks where state='done'")" = 10
check "slurm results bit-identical to the worker's (preempted one included)" \
  diff <(physics w.db) <(physics c.db)

# --- a campaign file through Slurm: campaign run --slurm (issue 30) ---------
echo "[${SECONDS} s] campaign run --slurm"
TINY="$ROOT/config/campaigns/tiny.toml"
"$RODFLOW" campaign run "$TINY" --db tiny.db --slurm --slurm-dir tinycamp --poll-seconds 0.5 \
  --checkpoint-minutes 0.05 > tiny-slurm.out 2>&1
check "campaign run --slurm exits 0" test $? -eq 0
check "campaign run --slurm: 4 tasks done" \
  test "$(sql tiny.db "select count(*) from tasks where state='done'")" = 4
check "campaign run --slurm: the chains as array elements" test -d tinycamp/tasks
check "campaign run --slurm: the study's status at the end" \
  grep -qE "^all +\[#+\] +4/4 +done" tiny-slurm.out
"$RODFLOW" campaign run "$TINY" --db tiny.db --slurm --slurm-dir tinycamp --poll-seconds 0.5 \
  > tiny-slurm2.out 2>&1
check "campaign run --slurm twice = once" grep -q "campaign 'tiny': 0 task(s) added" tiny-slurm2.out
check "campaign run --slurm twice: nothing submitted" bash -c "! grep -q 'task(s) submitted to Slurm' tiny-slurm2.out"
"$RODFLOW" campaign run "$TINY" --db tiny-w.db --workers 2 > tiny-workers.out 2>&1
check "campaign run --slurm: the bits of campaign run with local workers" \
  diff <(physics tiny-w.db) <(physics tiny.db)

# --- refine rounds through Slurm: [refine] with campaign run --slurm --------
echo "[${SECONDS} s] campaign run --slurm with refine rounds"
TR="$ROOT/config/campaigns/tiny-refine.toml"
"$RODFLOW" campaign run "$TR" --db tr.db --slurm --slurm-dir trcamp --poll-seconds 0.5 \
  > tr-slurm.out 2>&1
check "refine --slurm: exits 0" test $? -eq 0
check "refine --slurm: a round queued seeds" grep -qE "^refine: .*; queued: [1-9][0-9]* task\(s\)" tr-slurm.out
check "refine --slurm: the round's seeds went to Slurm and were ingested" \
  test "$(sql tr.db "select count(*) from tasks where id > 6 and state = 'done' and coalesce(slurm_job, '') != ''")" -ge 1
check "refine --slurm: every task done" test "$(sql tr.db "select count(*) from tasks where state != 'done'")" = 0
check "refine --slurm: the rounds end at the target or the budget" \
  grep -qE "^refine: .*(every curve at the target|the budget is spent|no seed fits)" tr-slurm.out
"$RODFLOW" campaign run "$TR" --db tr.db --slurm --slurm-dir trcamp --poll-seconds 0.5 \
  > tr-slurm2.out 2>&1
check "refine --slurm twice = once: nothing submitted" \
  bash -c "! grep -q 'task(s) submitted to Slurm' tr-slurm2.out && ! grep -q 'queued: [1-9]' tr-slurm2.out"

echo "$pass passed, $fails failed"
test $fails -eq 0
