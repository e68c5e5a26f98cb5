#!/usr/bin/env bash
# Proves that a change altered no bit of any result: a fixed set of tasks run
# by a reference binary and by this build must give equal `rodflow run
# --json` (all but the timing and thread fields) and equal output.h5 (h5diff,
# every dataset and attribute), for 1 and 2 threads; the same warm-start
# chain through the job service must export the same results and hashes; a
# checkpoint written by the reference binary, killed mid-run, must resume in
# this build to the results of an uninterrupted reference run (frictional
# runs too, where the reference has friction); and the
# committed campaign data must import with every task hash checked and export
# byte-identical.
#
# Usage: scripts/bits_vs_build.sh REF_BINARY [NEW_BINARY]
#   NEW_BINARY defaults to build/jobrunner/rodflow. FRICTION=0 leaves the
#   frictional checks out (for a reference older than 42b7509, whose
#   frictional bits differ on purpose). Prints one line per check
#   and "bits_vs_build: all N checks equal"; exits 1 at the first difference.
#   Takes about 1-2 CPU-minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
REF="${1:?usage: scripts/bits_vs_build.sh REF_BINARY [NEW_BINARY]}"
NEW="${2:-build/jobrunner/rodflow}"
REF=$(realpath "$REF"); NEW=$(realpath "$NEW")
for b in "$REF" "$NEW"; do
  [ -x "$b" ] || { echo "bits_vs_build: '$b' is not an executable" >&2; exit 2; }
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
n=0
pass() { n=$((n + 1)); echo "equal: $*"; }
# Kills worker PID once its task has written a second checkpoint under DIR
# (mid-run, whatever the machine's speed); fails if it finished first.
kill_mid_run() {
  local pid=$1 dir=$2 t=0
  until compgen -G "$dir/task-*/checkpoint.prev.h5" > /dev/null; do
    kill -0 "$pid" 2>/dev/null || fail "the reference worker finished before its second checkpoint"
    sleep 0.05
    t=$((t + 1))
    [ "$t" -lt 2400 ] || fail "no second checkpoint after 120 s"
  done
  sleep 0.3
  kill -KILL "$pid" 2>/dev/null || fail "the reference worker finished before it was killed"
  wait "$pid" 2>/dev/null || true
}
fail() { echo "bits_vs_build: DIFFERENT: $*" >&2; exit 1; }

# run --json without the fields that measure the machine, not the physics.
physics_json() {
  /usr/bin/python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
for k in ("threads", "wall_seconds", "particle_steps_per_second", "shear_wall_seconds",
          "shear_particle_steps_per_second", "cpu_seconds", "git_hash", "version",
          "build_type", "compiler", "host"):
    d.pop(k, None)
# The one renaming since 081ead0 (the newcomer issue): the measured I, once a
# second "inertial" key (of which a JSON reader keeps the last), is now
# "inertial_measured"; the requested I is "inertial". Read as the old file reads.
if "inertial_measured" in d:
    d["inertial"] = d.pop("inertial_measured")
    d["inertial_err"] = d.pop("inertial_measured_err")
print(json.dumps(d, sort_keys=True))' "$1"
}

# The exported CSV without the columns that measure the machine or name the build.
physics_csv() {
  /usr/bin/python3 -c '
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
# errors_not_converged (schema 6) is a column the reference binary does not
# write; it restates the convergence of the estimates, which the results compare.
drop = {"wall_seconds", "particle_steps_per_second", "cpu_seconds", "version", "git_hash",
        "build_type", "compiler", "host", "finished_at", "errors_not_converged"}
for r in rows:
    print({k: v for k, v in r.items() if k not in drop})' "$1"
}

run_case() {  # run_case NAME OPTIONS...
  local name="$1"; shift
  for threads in 1 2; do
    for which in ref new; do
      local bin="$REF"; [ "$which" = new ] && bin="$NEW"
      rm -f "$T/$which.h5"  # (run refuses to overwrite its output)
      "$bin" run "$@" --threads "$threads" --json --quiet --output "$T/$which.h5" > "$T/$which.json" \
        2> >(grep -v "older name of '--out'" >&2)
    done
    # dissipation_ring_area (since 6f2ae68) is a key an older reference does
    # not write: it depends on Q and the ring counts only, not on the run.
    if ! grep -q '"dissipation_ring_area"' "$T/ref.json"; then
      /usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); d.pop("dissipation_ring_area", None); json.dump(d, open(sys.argv[1], "w"))' "$T/new.json"
    fi
    [ "$(physics_json "$T/ref.json")" = "$(physics_json "$T/new.json")" ] ||
      fail "$name, $threads thread(s): run --json"
    # Datasets an older reference binary does not write: final/angular_velocities
    # (frictional runs, since 57d8950) and dissipation/ring_area (since 6f2ae68,
    # from Q and the ring counts alone). Where the reference lacks one, every
    # other dataset and attribute is compared (the state they derive from is).
    local skip=()
    for path in /final/angular_velocities /dissipation/ring_area; do
      if h5ls "$T/new.h5$path" > /dev/null 2>&1 && ! h5ls "$T/ref.h5$path" > /dev/null 2>&1; then
        skip+=(--exclude-path "$path")
      fi
    done
    h5diff "${skip[@]}" "$T/ref.h5" "$T/new.h5" > "$T/h5diff.txt" 2>&1 || {
      head -20 "$T/h5diff.txt" >&2; fail "$name, $threads thread(s): output.h5"; }
    pass "$name, $threads thread(s): run --json and output.h5"
  done
}

SHORT=(--particles 200 --inertial 0.05 --strain-equilibrate 0.3 --strain-average 0.3)
run_case "spheres" --q 1 --seed 1 "${SHORT[@]}"
run_case "spheres on the rod path" --q 1 --seed 2 --rod-path "${SHORT[@]}"
run_case "Q = 1.05, dissipation map" --q 1.05 --seed 3 --dissipation-map "${SHORT[@]}"
run_case "Q = 2, dissipation map" --q 2 --seed 4 --dissipation-map "${SHORT[@]}"
run_case "Q = 2, automatic stopping" --q 2 --seed 5 --particles 200 --inertial 0.05 \
  --target-error 0.02 --strain-average 0.5 --sample-strain 0.005 --strain-max 4
run_case "Q = 1.05, volume control" --q 1.05 --seed 6 --volume-fraction 0.6 "${SHORT[@]}"

# Friction (where the reference binary has it): the tangential law with its
# contact history, spheres (spinning path) and rods, 1 and 2 threads.
# Frictional bits changed on purpose at 42b7509 (the tangential law's
# arithmetic, docs/physics.md#friction): against an older reference, run with
# FRICTION=0 to leave the frictional checks out.
if [ "${FRICTION:-1}" = 0 ]; then
  echo "note: FRICTION=0: the frictional checks are left out"
  FRICTION_REF=0
elif "$REF" run --help 2>/dev/null | grep -q -- '--friction'; then
  run_case "frictional spheres, mu_p = 0.5" --q 1 --seed 8 --friction 0.5 "${SHORT[@]}"
  run_case "frictional Q = 2, mu_p = 0.1, dissipation map" --q 2 --seed 9 --friction 0.1 \
    --dissipation-map "${SHORT[@]}"
  FRICTION_REF=1
else
  echo "note: $REF has no --friction; the frictional checks are left out"
  FRICTION_REF=0
fi

# A warm-start chain through the job service: hashes, parents and results.
for which in ref new; do
  bin="$REF"; [ "$which" = new ] && bin="$NEW"
  chain=(--inertial 0.1,0.05 --seeds 1 --particles 150 --warm-start --strain-equilibrate 0.3
         --strain-equilibrate-warm 0.2 --strain-average 0.3)
  "$bin" submit --db "$T/$which.db" --q 1 "${chain[@]}" > /dev/null
  "$bin" submit --db "$T/$which.db" --q 2 "${chain[@]}" --dissipation-map > /dev/null
  "$bin" worker --db "$T/$which.db" --workdir "$T/$which-work" --until-empty --quiet
  "$bin" export-results --db "$T/$which.db" --out "$T/$which.csv"
done
[ "$(physics_csv "$T/ref.csv")" = "$(physics_csv "$T/new.csv")" ] ||
  fail "warm-start chain (submit, worker, export-results)"
pass "warm-start chain: task hashes, parents and results"

# A checkpoint of the reference binary, killed mid-run, resumed by this build.
"$REF" submit --db "$T/resume.db" --q 2 --inertial 0.05 --seeds 7 --particles 200 \
  --strain-equilibrate 1.5 --strain-average 4 > /dev/null
cp "$T/resume.db" "$T/whole.db"
"$REF" worker --db "$T/whole.db" --workdir "$T/whole-work" --until-empty --quiet
"$REF" export-results --db "$T/whole.db" --out "$T/whole.csv"
"$REF" worker --db "$T/resume.db" --workdir "$T/resume-work" --until-empty --quiet \
  --checkpoint-minutes 0.005 --lease-seconds 1 --heartbeat-seconds 0.2 &
pid=$!
kill_mid_run "$pid" "$T/resume-work"
sleep 1.5  # the killed worker's lease runs out
"$NEW" worker --db "$T/resume.db" --workdir "$T/resume-work" --until-empty --quiet
"$NEW" export-results --db "$T/resume.db" --out "$T/resume.csv"
grep -h "resumed from" "$T"/resume-work/logs/*.log || fail "this build did not resume from a checkpoint"
[ "$(physics_csv "$T/whole.csv")" = "$(physics_csv "$T/resume.csv")" ] ||
  fail "a reference checkpoint resumed by this build"
pass "a reference checkpoint (killed after its second checkpoint) resumed by this build"

# A frictional checkpoint (contact history included) of the reference, resumed
# by this build.
if [ "$FRICTION_REF" = 1 ]; then
  "$REF" submit --db "$T/fresume.db" --q 1.05 --inertial 0.05 --seeds 7 --particles 200 \
    --friction 0.5 --strain-equilibrate 1.5 --strain-average 4 > /dev/null
  cp "$T/fresume.db" "$T/fwhole.db"
  "$REF" worker --db "$T/fwhole.db" --workdir "$T/fwhole-work" --until-empty --quiet
  "$REF" export-results --db "$T/fwhole.db" --out "$T/fwhole.csv"
  "$REF" worker --db "$T/fresume.db" --workdir "$T/fresume-work" --until-empty --quiet \
    --checkpoint-minutes 0.005 --lease-seconds 1 --heartbeat-seconds 0.2 &
  pid=$!
  kill_mid_run "$pid" "$T/fresume-work"
  sleep 1.5
  "$NEW" worker --db "$T/fresume.db" --workdir "$T/fresume-work" --until-empty --quiet
  "$NEW" export-results --db "$T/fresume.db" --out "$T/fresume.csv"
  grep -h "resumed from" "$T"/fresume-work/logs/*.log > /dev/null ||
    fail "this build did not resume from the frictional checkpoint"
  [ "$(physics_csv "$T/fwhole.csv")" = "$(physics_csv "$T/fresume.csv")" ] ||
    fail "a frictional reference checkpoint resumed by this build"
  pass "a frictional reference checkpoint (killed after its second checkpoint) resumed by this build"
fi

# The committed data: every hash checked on import, exported byte-identical.
for data in docs/data/*.csv; do
  # Results exports only (their header begins with the task hash); the
  # step-response series are a table of the fit, not tasks.
  head -c 11 "$data" | grep -q '^params_hash' || continue
  "$NEW" import-results --db "$T/import.db" "$data" > /dev/null
  "$NEW" export-results --db "$T/import.db" --out "$T/export.csv"
  cmp -s "$data" "$T/export.csv" || fail "$data: import (hashes checked) and export"
  rm -f "$T/import.db" "$T/export.csv"
  pass "$data: every task hash checked on import, export byte-identical"
done
echo "bits_vs_build: all $n checks equal ($REF against $NEW)"
