#!/usr/bin/env bash
# Runs the same sheared granular system in rodflow and in Debian's LAMMPS
# (lmp, package lammps) and prints one table: the speed of each code
# (particle-steps per second, one core each), their ratio, and mu, p, N1, N2,
# Z and phi of each with block-averaged errors and whether they agree
# (docs/notes/lammps.md).
#
# System: polydisperse spheres (radius std 10 % of the mean; frictionless
# unless --friction),
# linear spring k = 1 with one velocity damping b for all pairs (e = 0.5),
# volume control at phi, Lees-Edwards shear at gamma_dot = I sqrt(p_y),
# dt = t_c/100, Verlet skin 0.3 in both codes (--skin S: S in both, in units of
# the mean diameter; rodflow refuses S outside (0, 2]).
#
# Protocol: (1) rodflow prepares the packing and shears it over
# --strain-prep (run "prep"); its final state is the common start, written as
# a LAMMPS data file (triclinic box, xy = Lees-Edwards offset). (2) LAMMPS runs
# a two-particle check of its contact law (e, no tangential force), then the
# measured segment (--strain-measure) from that start. (3) rodflow, which
# cannot start from a given configuration, reruns with the same seed and
# strain-equilibrate = the exact strain of run "prep": it is deterministic, so
# it passes through the same start state bit for bit, then averages over the
# same segment. Both timed runs are pinned to one CPU (--cpu, default 0),
# one after the other.
#
# Usage: scripts/compare_lammps.sh [--build-dir build] [--workdir DIR]
#          [--particles 2000] [--phi 0.62] [--inertial 1e-2] [--seed 1]
#          [--strain-prep 2] [--strain-measure 8] [--cpu 0] [--skin 0.3]
#          [--friction MU [--tangential-stiffness 0.2857142857142857 (2/7)]
#           [--tangential-damping 0.5]
#           [--strain-transient 1]]
# Work files (data file, inputs, logs, series, table.md) go to --workdir
# (default: a new /tmp/compare_lammps.XXXXXX). About 9-11 minutes on 2 cores.
# --friction MU: Coulomb friction with history in both codes (rodflow
# --friction; LAMMPS pair granular `tangential linear_history k_t x_gt MU`,
# spheres rotate under fix nve/sphere; the second LAMMPS speed row is
# gran/hooke/history). LAMMPS starts with zero contact history and zero spin
# (rodflow's output holds no angular velocities), so the first
# --strain-transient of the segment (default 1 with friction, 0 without) is
# run in both and dropped from both series.
# --speed-only R: speed alone, side by side: after the start state, R rounds
# of LAMMPS's faster style (gran/hooke, or gran/hooke/history with friction)
# over --speed-strain S (default 0.5) from the start state, then rodflow over
# the same start and S (its shear phase: the start's shear plus S), one after
# the other on the pinned core; prints each round, the medians and their
# ratio (no physics table; the machine's noise shows in the rounds).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD_DIR=build
WORK=""
N=2000
PHI=0.62
INERTIAL=1e-2
SEED=1
STRAIN_PREP=2
STRAIN_MEASURE=8
SKIN=0.3
CPU=0
MU=0
KT=0.2857142857142857   # 2/7, rodflow's default
XGT=0.5
TRANSIENT=""
SPEED_REPS=0
SPEED_STRAIN=0.5
while (($#)); do
  case "$1" in
    --build-dir) BUILD_DIR="$2"; shift 2 ;;
    --workdir) WORK="$2"; shift 2 ;;
    --particles) N="$2"; shift 2 ;;
    --phi) PHI="$2"; shift 2 ;;
    --inertial) INERTIAL="$2"; shift 2 ;;
    --seed) SEED="$2"; shift 2 ;;
    --strain-prep) STRAIN_PREP="$2"; shift 2 ;;
    --strain-measure) STRAIN_MEASURE="$2"; shift 2 ;;
    --cpu) CPU="$2"; shift 2 ;;
    --skin) SKIN="$2"; shift 2 ;;
    --friction) MU="$2"; shift 2 ;;
    --tangential-stiffness) KT="$2"; shift 2 ;;
    --tangential-damping) XGT="$2"; shift 2 ;;
    --strain-transient) TRANSIENT="$2"; shift 2 ;;
    --speed-only) SPEED_REPS="$2"; shift 2 ;;
    --speed-strain) SPEED_STRAIN="$2"; shift 2 ;;
    -h|--help) sed -n '2,46p' "$0"; exit 0 ;;
    *) echo "compare_lammps: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

log() { echo "compare_lammps: $*" >&2; }
FRICTIONAL=$(/usr/bin/python3 -c "import sys; print(1 if float(sys.argv[1]) > 0 else 0)" "$MU")
if [ -z "$TRANSIENT" ]; then
  if [ "$FRICTIONAL" = 1 ]; then TRANSIENT=1; else TRANSIENT=0; fi
fi
FRIC_PY=(--friction "$MU" --tangential-stiffness "$KT" --tangential-damping "$XGT")
T0=$SECONDS

# Build rodflow (and install its packages) exactly as the other scripts do.
scripts/setup.sh "$BUILD_DIR" >/dev/null
R="$BUILD_DIR/jobrunner/rodflow"
PY=/usr/bin/python3   # Debian's python3 with numpy and h5py (setup.sh installs them)
HELPER=scripts/compare_lammps.py

if ! command -v lmp >/dev/null 2>&1; then
  log "installing lammps (apt-get)"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq lammps >/dev/null
fi
LMP="$(command -v lmp)"

# One core each, never concurrently.
PIN=()
if command -v taskset >/dev/null 2>&1 && taskset -c "$CPU" true 2>/dev/null; then PIN=(taskset -c "$CPU"); fi
export OMP_NUM_THREADS=1

if [ -z "$WORK" ]; then WORK="$(mktemp -d /tmp/compare_lammps.XXXXXX)"; fi
mkdir -p "$WORK"
log "work files in $WORK"

RUN_ARGS=(run --q 1 --volume-fraction "$PHI" --inertial "$INERTIAL" --particles "$N"
          --seed "$SEED" --skin "$SKIN" --json --quiet)
if [ "$FRICTIONAL" = 1 ]; then
  RUN_ARGS+=(--friction "$MU" --tangential-stiffness "$KT" --tangential-damping "$XGT")
fi
# The segment: the transient (dropped from both series) and the measured strain.
STRAIN_SEGMENT=$(/usr/bin/python3 -c "import sys; print(repr(float(sys.argv[1]) + float(sys.argv[2])))" "$TRANSIENT" "$STRAIN_MEASURE")

# 1. rodflow: preparation + shear to steady state -> the common start state.
log "rodflow: prepare and shear over strain $STRAIN_PREP (start state)"
"${PIN[@]}" "$R" "${RUN_ARGS[@]}" --strain-equilibrate "$STRAIN_PREP" --strain-average 0.01 \
  --out "$WORK/start.h5" > "$WORK/start.json"
read -r GAMMA_DOT DT B SAMPLE STEPS START_STRAIN FIRST_STEP < <("$PY" "$HELPER" plan "$WORK/start.json" "$STRAIN_SEGMENT")
[ -n "${FIRST_STEP:-}" ] || { log "cannot read $WORK/start.json"; exit 1; }
# fix deform updates the box at the end of a step, rodflow its offset before
# the forces: a tilt one step ahead (gamma_dot L_y dt) makes the image offset
# the same in both codes at every force evaluation.
LY=$("$PY" -c "import h5py,sys; print(repr(float(h5py.File(sys.argv[1])['final/box'][1])))" "$WORK/start.h5")
LEAD=$("$PY" -c "import sys; print(repr(float(sys.argv[1]) * float(sys.argv[2]) * float(sys.argv[3])))" "$GAMMA_DOT" "$LY" "$DT")
"$PY" "$HELPER" datafile "$WORK/start.h5" "$WORK/start.data" --lead "$LEAD"

# 2. LAMMPS: is the installed contact law the intended one? (two particles, seconds)
mkdir -p "$WORK/collision"
"$PY" "$HELPER" collision-input "$WORK/collision" --k 1 --b "$B" --dt "$DT" "${FRIC_PY[@]}"
COLL=(headon oblique)
[ "$FRICTIONAL" = 1 ] && COLL+=(friction)
for t in "${COLL[@]}"; do
  (cd "$WORK/collision" && "$LMP" -in "$t.in" -log "$t.log" -screen none -nocite)
done
"$PY" "$HELPER" collision-check "$WORK/collision" --b "$B" --e 0.5 >&2

# Speed alone (--speed-only R): R rounds, LAMMPS's faster style then rodflow.
if [ "$SPEED_REPS" -gt 0 ]; then
  HOOKE_STYLE=gran/hooke
  [ "$FRICTIONAL" = 1 ] && HOOKE_STYLE=gran/hooke/history
  read -r _ _ _ _ SPEED_STEPS _ _ < <("$PY" "$HELPER" plan "$WORK/start.json" "$SPEED_STRAIN")
  "$PY" "$HELPER" input --data "$WORK/start.data" --series "$WORK/speed_series.txt" \
    --input "$WORK/speed.in" --k 1 --b "$B" --dt "$DT" --gamma-dot "$GAMMA_DOT" \
    --skin "$SKIN" --ly "$LY" --steps "$SPEED_STEPS" --sample "$SAMPLE" --thermo "$SPEED_STEPS" \
    --first-step "$FIRST_STEP" --style "$HOOKE_STYLE" "${FRIC_PY[@]}"
  END_STRAIN=$("$PY" -c "import sys; print(repr(float(sys.argv[1]) + float(sys.argv[2])))" "$START_STRAIN" "$SPEED_STRAIN")
  log "speed: $SPEED_REPS round(s) of $SPEED_STEPS steps (strain $SPEED_STRAIN), $HOOKE_STYLE then rodflow"
  echo "| round | LAMMPS $HOOKE_STYLE | rodflow | ratio | 1-min load before |"
  echo "|---|---|---|---|---|"
  lam=() rod=()
  for ((k = 1; k <= SPEED_REPS; k++)); do
    load=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo '?')
    (cd "$WORK" && "${PIN[@]}" "$LMP" -in speed.in -log "speed_lammps_$k.log" -screen none -nocite)
    l=$("$PY" -c "
import sys; sys.path.insert(0, 'scripts'); import compare_lammps as c
g = c.lammps_log(sys.argv[1]); print(repr(g['steps'] * g['atoms'] / g['loop_s']))" "$WORK/speed_lammps_$k.log")
    rm -f "$WORK/speed_rodflow.h5"
    "${PIN[@]}" "$R" "${RUN_ARGS[@]}" --strain-equilibrate "$END_STRAIN" --strain-average 0.01 \
      --out "$WORK/speed_rodflow.h5" > "$WORK/speed_rodflow_$k.json"
    r=$("$PY" -c "import json, sys; print(repr(json.load(open(sys.argv[1]))['shear_particle_steps_per_second']))" "$WORK/speed_rodflow_$k.json")
    lam+=("$l") rod+=("$r")
    "$PY" -c "import sys; l, r = map(float, sys.argv[1:3]); print(f'| {sys.argv[3]} | {l:.4g} | {r:.4g} | {r / l:.2f} | {sys.argv[4]} |')" "$l" "$r" "$k" "$load"
  done
  "$PY" -c "
import statistics, sys
n = int(sys.argv[1]); lam = list(map(float, sys.argv[2:2 + n])); rod = list(map(float, sys.argv[2 + n:]))
ml, mr = statistics.median(lam), statistics.median(rod)
print(f'| median | {ml:.4g} | {mr:.4g} | {mr / ml:.2f} | |')" "$SPEED_REPS" "${lam[@]}" "${rod[@]}"
  echo "(particle-steps/s, one core each, pinned: ${PIN[*]:-no}; rodflow's shear phase, its start's shear included; files in $WORK)"
  exit 0
fi

# 3. LAMMPS: the measured segment from the start state.
"$PY" "$HELPER" input --data "$WORK/start.data" --series "$WORK/lammps_series.txt" \
  --input "$WORK/segment.in" --k 1 --b "$B" --dt "$DT" --gamma-dot "$GAMMA_DOT" \
  --skin "$SKIN" --ly "$LY" --steps "$STEPS" --sample "$SAMPLE" --thermo $((10 * SAMPLE)) --first-step "$FIRST_STEP" \
  "${FRIC_PY[@]}"
log "LAMMPS: $STEPS steps (strain $STRAIN_SEGMENT) from the start state"
LOAD_L=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo '?')
(cd "$WORK" && "${PIN[@]}" "$LMP" -in segment.in -log lammps.log -screen none -nocite)
# The same segment with LAMMPS's older gran/hooke style (faster; damping per
# pair mass, see compare_lammps.py): its speed is the second LAMMPS row.
# With friction: gran/hooke/history.
HOOKE_STYLE=gran/hooke
[ "$FRICTIONAL" = 1 ] && HOOKE_STYLE=gran/hooke/history
"$PY" "$HELPER" input --data "$WORK/start.data" --series "$WORK/lammps_hooke_series.txt" \
  --input "$WORK/segment_hooke.in" --k 1 --b "$B" --dt "$DT" --gamma-dot "$GAMMA_DOT" \
  --skin "$SKIN" --ly "$LY" --steps "$STEPS" --sample "$SAMPLE" --thermo $((10 * SAMPLE)) \
  --first-step "$FIRST_STEP" --style "$HOOKE_STYLE" "${FRIC_PY[@]}"
log "LAMMPS ($HOOKE_STYLE): the same $STEPS steps"
(cd "$WORK" && "${PIN[@]}" "$LMP" -in segment_hooke.in -log lammps_hooke.log -screen none -nocite)

# 4. rodflow: the same trajectory up to the start state, then the same segment.
log "rodflow: rerun to the start state (strain $START_STRAIN), then strain $STRAIN_SEGMENT"
LOAD_R=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo '?')
"${PIN[@]}" "$R" "${RUN_ARGS[@]}" --strain-equilibrate "$START_STRAIN" \
  --strain-average "$STRAIN_SEGMENT" --out "$WORK/rodflow.h5" > "$WORK/rodflow.json"

# 5. The table.
"$PY" "$HELPER" report --rodflow-prep-json "$WORK/start.json" --rodflow-json "$WORK/rodflow.json" \
  --rodflow-h5 "$WORK/rodflow.h5" --start-h5 "$WORK/start.h5" --data-json "$WORK/start.data.json" \
  --lammps-log "$WORK/lammps.log" --lammps-series "$WORK/lammps_series.txt" \
  --lammps-hooke-log "$WORK/lammps_hooke.log" --lammps-hooke-style "$HOOKE_STYLE" \
  --strain-transient "$TRANSIENT" "${FRIC_PY[@]}" \
  --gamma-dot "$GAMMA_DOT" --dt "$DT" --b "$B" --skin "$SKIN" --sample "$SAMPLE" \
  --json-out "$WORK/table.json" | tee "$WORK/table.md"
echo
ROD_HASH=$("$PY" -c "import json,sys; print(json.load(open(sys.argv[1])).get('git_hash', '?'))" "$WORK/rodflow.json")
echo "LAMMPS: $("$LMP" -h | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -1)" \
     "(Debian lammps $(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo '?')); rodflow $ROD_HASH;" \
     "pinned: ${PIN[*]:-no}; 1-min load average before the LAMMPS / rodflow timed runs: $LOAD_L / $LOAD_R" \
     "(on $(nproc --all) cores; above ~1 means something else was running); script time $((SECONDS - T0)) s; files in $WORK"
