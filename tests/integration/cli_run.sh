#!/usr/bin/env bash
# Integration test of `rodflow run`: drives the real executable.
# Usage: cli_run.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$1"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

# Version.
"$RODFLOW" --version > "$TMP/version" 2>&1
check "version prints rodflow" grep -q "^rodflow [0-9]" "$TMP/version"

# A tiny run with --json: every documented key is present, numbers finite.
SMALL=(--q 1 --inertial 0.1 --particles 120 --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02)
"$RODFLOW" run "${SMALL[@]}" --json > "$TMP/a.json" 2> "$TMP/a.err"
check "small run exits 0" test $? -eq 0
for key in mu mu_err n1 n1_err n2 n2_err phi phi_err z z_err z_nr theta_av s steps \
           wall_seconds particle_steps_per_second velocity_profile_vx; do
  check "json has $key" grep -q "\"$key\":" "$TMP/a.json"
done
check "json has no NaN" bash -c "! grep -qiE 'nan|inf' '$TMP/a.json'"
check "progress on stderr" grep -q "strain" "$TMP/a.err"

# Identical inputs give bit-identical outputs (apart from the timings).
"$RODFLOW" run "${SMALL[@]}" --json --quiet > "$TMP/b.json" 2>/dev/null
strip() { grep -vE '"(shear_)?(wall_seconds|particle_steps_per_second)"' "$1"; }
check "identical inputs, identical outputs" diff <(strip "$TMP/a.json") <(strip "$TMP/b.json")

# Threads change no bit: rods (Q = 2) on 1 and 2 threads give the same JSON.
RODS=(--q 2 --inertial 0.1 --particles 300 --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02)
"$RODFLOW" run "${RODS[@]}" --json --quiet --threads 1 > "$TMP/t1.json" 2>/dev/null
"$RODFLOW" run "${RODS[@]}" --json --quiet --threads 2 > "$TMP/t2.json" 2>/dev/null
check "json records the threads" grep -q '"threads": 2' "$TMP/t2.json"
strip_threads() { strip "$1" | grep -v '"threads"'; }
check "2 threads, the bits of 1 thread" diff <(strip_threads "$TMP/t1.json") <(strip_threads "$TMP/t2.json")
"$RODFLOW" run "${RODS[@]}" --threads 0 > /dev/null 2> "$TMP/t0.err"
check "threads 0 refused with exit 2" test $? -eq 2
check "threads 0 message names the range" grep -qF "an integer in [1, 1024]" "$TMP/t0.err"

# The same run from a TOML file, and a command-line override after it.
cat > "$TMP/run.toml" <<TOML
q = 1
inertial = 0.1
particles = 120
strain-equilibrate = 0.2
strain-average = 0.3
sample-strain = 0.02
TOML
"$RODFLOW" run --config "$TMP/run.toml" --json --quiet > "$TMP/c.json" 2>/dev/null
check "config file equals options" diff <(strip "$TMP/a.json") <(strip "$TMP/c.json")

# The dashpot's mass (docs/physics.md#damping-and-collision-time): "mean"
# is the default run bit for bit; "pair" (each pair's reduced mass) changes
# the polydisperse run; the TOML key is the option's.
"$RODFLOW" run "${SMALL[@]}" --damping-mass mean --json --quiet > "$TMP/dm.json" 2>/dev/null
check "damping-mass mean: the default's bits" diff <(strip "$TMP/a.json") <(strip "$TMP/dm.json")
"$RODFLOW" run "${SMALL[@]}" --damping-mass pair --json --quiet > "$TMP/dp.json" 2>/dev/null
check "damping-mass pair exits 0" test $? -eq 0
check "damping-mass pair: another run" bash -c "! diff -q <(grep '\"mu\":' '$TMP/a.json') <(grep '\"mu\":' '$TMP/dp.json') > /dev/null"
printf 'damping-mass = "pair"\n' >> "$TMP/run.toml"
"$RODFLOW" run --config "$TMP/run.toml" --json --quiet > "$TMP/dc.json" 2>/dev/null
check "damping-mass from a config file" diff <(strip "$TMP/dp.json") <(strip "$TMP/dc.json")

# Automatic stopping: the JSON says why the run stopped and where the
# averages began; --out writes the HDF5 file with the same record.
"$RODFLOW" run --q 1 --inertial 0.1 --particles 150 --target-error 0.02 --strain-average 0.5 \
  --strain-max 6 --json --quiet --out "$TMP/auto.h5" > "$TMP/auto.json" 2>/dev/null
check "target-error run exits 0" test $? -eq 0
check "stop reason recorded" grep -qE '"stop_reason": "(target_error|max_strain)"' "$TMP/auto.json"
check "steady-state strain recorded" grep -q '"strain_steady":' "$TMP/auto.json"
check "fixed runs say so" grep -q '"stop_reason": "fixed_strain"' "$TMP/a.json"
check "output file written" test -s "$TMP/auto.h5"
if command -v h5dump > /dev/null; then
  check "output file has the stop reason" bash -c "h5dump -a /averages/mean/stop_reason '$TMP/auto.h5' | grep -qE 'target_error|max_strain'"
fi

# Bad values: exit 2, a message naming the value and the allowed range.
bad() {  # bad NAME EXPECTED_TEXT ARGS...
  local name="$1" text="$2"; shift 2
  "$RODFLOW" run "$@" > "$TMP/out" 2> "$TMP/err"
  local rc=$?
  check "$name: exit code 2 (got $rc)" test $rc -eq 2
  check "$name: message" grep -q -- "$text" "$TMP/err"
}
bad "Q < 1" "aspect ratio q = 0.5" --q 0.5
bad "I = 0" "inertial number I = 0" --inertial 0
bad "I < 0" "inertial number I = -0.1" --inertial=-0.1
bad "e > 1" "restitution e = 1.5" --restitution 1.5
bad "e = 0" "restitution e = 0" --restitution 0
bad "too few particles" "too few particles for the box" --q 3 --particles 40
bad "unknown target quantity" "target-quantity = 'eta'" --target-error 0.01 --target-quantity eta
bad "max strain below the averaging" "strain-max = 1" --target-error 0.01 --strain-max 1
bad "negative controller gain" "controller-gain = -1" --controller-gain=-1
bad "unknown damping mass" "damping-mass = 'heavy' is not allowed: one of mean, pair" --damping-mass heavy
printf 'q = 1\nbogus = 3\n' > "$TMP/bad.toml"
bad "unknown config key" "unknown key 'bogus'" --config "$TMP/bad.toml"
bad "missing config" "cannot read config file" --config "$TMP/none.toml"
"$RODFLOW" run --no-such-option > /dev/null 2> "$TMP/err"
check "unknown option rejected" test $? -ne 0

# A run that blows up is reported as such (exit 3), with no result.
"$RODFLOW" run --q 1 --inertial 0.1 --particles 120 --dt-fraction 0.25 --pressure 0.5 \
  --strain-equilibrate 0.5 --strain-average 0.5 --json > "$TMP/blow.json" 2> "$TMP/blow.err"
rc=$?
check "blow-up exit code 3 (got $rc)" test $rc -eq 3
check "blow-up message" grep -q "numerical blow-up at step" "$TMP/blow.err"
check "blow-up writes no result" test ! -s "$TMP/blow.json"

echo "$pass passed, $fails failed"
test $fails -eq 0
