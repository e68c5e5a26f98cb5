#!/usr/bin/env bash
# Production speed of this checkout against another commit, built side by
# side and run alternately in one session: the shear phase of `rodflow run`
# (shear_particle_steps_per_second: stress control, steady packing after the
# preparation, sampling every strain 0.01), one core, medians.
#
# Usage: scripts/bench_vs_commit.sh [--ref COMMIT] [--q "1 1.05 2"] [--n 1000]
#          [--reps 3] [--strain 0.3] [--threads 1] [--cpu 0]
# Defaults: the parent commit of the engine change (HEAD~1 unless given),
# Q = 1, 1.05 and 2, N = 1000, I = 1e-2, seed 3, strains 0.3 + 0.3.
# The reference is built (Release, no tests) in /tmp/rodflow-ref-<hash>.
# One-thread runs are pinned to CPU --cpu (0 unless given: pick an idle one).
set -euo pipefail
cd "$(dirname "$0")/.."
REF=HEAD~1
QS="1 1.05 2"
N=1000
REPS=3
STRAIN=0.3
THREADS=1
CPU=0
while (($#)); do
  case "$1" in
    --ref) REF="$2"; shift 2 ;;
    --q) QS="$2"; shift 2 ;;
    --n) N="$2"; shift 2 ;;
    --reps) REPS="$2"; shift 2 ;;
    --strain) STRAIN="$2"; shift 2 ;;
    --threads) THREADS="$2"; shift 2 ;;
    --cpu) CPU="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "bench_vs_commit: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
scripts/setup.sh build >/dev/null
HASH=$(git rev-parse --short "$REF")
DIR=/tmp/rodflow-ref-$HASH
if [ ! -x "$DIR/build/jobrunner/rodflow" ]; then
  rm -rf "$DIR"
  git worktree add --detach "$DIR" "$HASH" >/dev/null 2>&1 || git worktree add -f --detach "$DIR" "$HASH" >/dev/null
  cmake -S "$DIR" -B "$DIR/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DRODFLOW_BUILD_TESTS=OFF \
    -DRODFLOW_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$DIR/build" -j "$(nproc)" --target rodflow >/dev/null
fi
PIN=()
if command -v taskset >/dev/null 2>&1 && taskset -c "$CPU" true 2>/dev/null && [ "$THREADS" = 1 ]; then
  PIN=(taskset -c "$CPU")
fi
rate() {  # binary q [threads option]
  "${PIN[@]}" "$1" run --q "$2" --inertial 1e-2 --particles "$N" --seed 3 \
    --strain-equilibrate "$STRAIN" --strain-average "$STRAIN" --json --quiet "${@:3}" |
    python3 -c "import json,sys; print(json.load(sys.stdin)['shear_particle_steps_per_second'])"
}
echo "| Q | N | $HASH (reference) | $(git rev-parse --short HEAD) (this) | ratio | runs |"
echo "|---|---|---|---|---|---|"
for q in $QS; do
  a=(); b=()
  for ((r = 0; r < REPS; ++r)); do
    a+=("$(rate "$DIR/build/jobrunner/rodflow" "$q")")
    if [ "$THREADS" = 1 ]; then b+=("$(rate build/jobrunner/rodflow "$q")")
    else b+=("$(rate build/jobrunner/rodflow "$q" --threads "$THREADS")"); fi
  done
  python3 - "$q" "$N" "${#a[@]}" "${a[@]}" "${b[@]}" <<'PY'
import statistics, sys
q, n, k = sys.argv[1], sys.argv[2], int(sys.argv[3])
a = [float(x) for x in sys.argv[4:4 + k]]
b = [float(x) for x in sys.argv[4 + k:]]
ma, mb = statistics.median(a), statistics.median(b)
print(f"| {q} | {n} | {ma:.3g} | {mb:.3g} | {mb / ma:.2f} | "
      f"{', '.join(f'{x:.3g}' for x in a)} / {', '.join(f'{x:.3g}' for x in b)} |")
PY
done
echo
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores; particle-steps per second of the shear phase, medians of $REPS alternating runs"
