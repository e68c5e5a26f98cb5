#!/usr/bin/env bash
# Run time against error (issue 5). Runs, through the job queue, for Q = 1
# and Q = 2 at I = 10^-2 and 10^-2.5, one setting changed at a time from a
# base run:
#   dt      dt = t_c/25, /50, /100, /200, /400 (reference t_c/400)
#   n       N = 250 ... 2000 (4000 at --scale full; reference the largest)
#   strain  (equilibrate, average) = (1, 2), base, (5, 10), (25, 5) = the paper's protocol (reference)
#   skin    Verlet skin 0.1 ... 0.8 (the physics is the same: cost only)
#   seeds   10 seeds of the base run: is the spread of the means the reported error?
#           (rods also 8 seeds after a longer equilibration: strain 1 is transient for them)
#   auto    --target-error set to the paper protocol's error of mu, 3 seeds each:
#           CPU of automatic stopping against the fixed protocol for the same error
# then prints the table (scripts/accuracy.py) and plots error against cost.
#
# Usage: scripts/accuracy.sh [--scale reduced|full] [--out DIR] [--workers K]
#   reduced (default): base N = 250, strains 1 + 3, N up to 1000; at I = 10^-2.5 only the
#     dt study; about 60 CPU-minutes (30 min on 2 idle cores).
#   full: base N = 1000, strains 5 + 10, every study at both I; about 2 CPU-days.
#   smoke: tiny and short (a minute): checks that the script runs, measures nothing.
# Rerunning resumes: tasks already done are kept (the queue deduplicates).
set -euo pipefail
cd "$(dirname "$0")/.."
SCALE=reduced
OUT=accuracy
WORKERS=2
BUILD="${BUILD:-build}"
while [ $# -gt 0 ]; do
  case "$1" in
    --scale) SCALE="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --workers) WORKERS="$2"; shift 2 ;;
    *) echo "accuracy.sh: unknown argument '$1' (allowed: --scale reduced|full, --out DIR, --workers K)" >&2; exit 2 ;;
  esac
done
case "$SCALE" in
  reduced) N=250; EQ=1; AV=3; NS=250,500,1000; LOW_I_STUDIES="dt"; PEQ=25; PAV=5
           SEEDS=1,2,3,4,5,6,7,8,9,10; STRAINS="1:2 5:10"; LONG_EQ=6 ;;
  full) N=1000; EQ=5; AV=10; NS=250,500,1000,2000,4000; LOW_I_STUDIES="dt n strain skin"
        PEQ=25; PAV=5; SEEDS=1,2,3,4,5,6,7,8,9,10; STRAINS="1:2 2:4 10:20"; LONG_EQ=25 ;;
  smoke) N=150; EQ=0.3; AV=0.6; NS=150,300; LOW_I_STUDIES="dt"; PEQ=1; PAV=1
         SEEDS=1,2,3,4; STRAINS="0.2:0.4"; LONG_EQ=0.6 ;;  # a minute: checks the script, measures nothing
  *) echo "accuracy.sh: --scale '$SCALE' is not allowed: reduced, full or smoke" >&2; exit 2 ;;
esac
if ! [[ "$WORKERS" =~ ^[1-9][0-9]*$ ]]; then
  echo "accuracy.sh: --workers '$WORKERS' is not allowed: a positive integer" >&2; exit 2
fi
scripts/setup.sh "$BUILD" >/dev/null
R="./$BUILD/jobrunner/rodflow"
mkdir -p "$OUT"
DB="$OUT/accuracy.db"
LOG="$OUT/submit.log"
: > "$LOG"
sub() { "$R" submit --db "$DB" "$@" >> "$LOG"; }

# One point's studies: sub_point Q LOG10I STUDIES...
sub_point() {
  local q="$1" li="$2"; shift 2
  local base=(--q "$q" --log10-inertial="$li" --seeds 1 --particles "$N"
              --strain-equilibrate "$EQ" --strain-average "$AV")
  sub "${base[@]}"
  for study in "$@"; do
    case "$study" in
      dt) for f in 0.04 0.02 0.005 0.0025; do sub "${base[@]}" --dt-fraction "$f"; done ;;
      n) for n in ${NS//,/ }; do
           sub --q "$q" --log10-inertial="$li" --seeds 1 --particles "$n" \
             --strain-equilibrate "$EQ" --strain-average "$AV"
         done ;;
      strain) for ea in $STRAINS $PEQ:$PAV; do
                sub --q "$q" --log10-inertial="$li" --seeds 1 --particles "$N" \
                  --strain-equilibrate "${ea%%:*}" --strain-average "${ea##*:}"
              done ;;
      skin) for s in 0.1 0.2 0.5 0.8; do sub "${base[@]}" --skin "$s"; done ;;
      seeds) sub --q "$q" --log10-inertial="$li" --seeds "$SEEDS" --particles "$N" \
               --strain-equilibrate "$EQ" --strain-average "$AV" ;;
      seeds_long) sub --q "$q" --log10-inertial="$li" --seeds 1,2,3,4,5,6,7,8 --particles "$N" \
                    --strain-equilibrate "$LONG_EQ" --strain-average "$AV" ;;
      auto) sub --q "$q" --log10-inertial="$li" --seeds 1,2,3 --particles "$N" \
              --strain-equilibrate "$PEQ" --strain-average "$PAV" ;;
    esac
  done
}

run_workers() {
  for _ in $(seq "$WORKERS"); do
    "$R" worker --db "$DB" --workdir "$OUT/work" --until-empty --quiet --checkpoint-minutes 5 &
  done
  wait
}

start=$(date +%s)
for q in 1 2; do
  extra=""
  [ "$q" = 2 ] && extra=seeds_long  # rods order slowly: the calibration needs the steady state
  # shellcheck disable=SC2086
  sub_point "$q" -2 dt n strain skin seeds auto $extra
  # shellcheck disable=SC2086
  sub_point "$q" -2.5 $LOW_I_STUDIES
done
run_workers

# Stage 2: automatic stopping with the fixed protocol's error of mu as the
# target (the median over its 3 seeds), from a fresh packing like it.
for q in 1 2; do
  target=$(/usr/bin/python3 scripts/accuracy.py --db "$DB" --paper-strains "$PEQ" "$PAV" \
    --fixed-error "$q" -2)
  sub --q "$q" --log10-inertial=-2 --seeds 1,2,3 --particles "$N" \
    --target-error "$target" --strain-average "$(awk "BEGIN{print $PAV / 5}")" \
    --strain-max "$(awk "BEGIN{print 2 * ($PEQ + $PAV)}")"
done
run_workers
echo "accuracy.sh: $(( ($(date +%s) - start) / 60 )) min wall with $WORKERS workers" | tee "$OUT/wall.txt"

"$R" status --db "$DB"
mkdir -p docs/figures
/usr/bin/python3 scripts/accuracy.py --db "$DB" --base-n "$N" --base-strains "$EQ" "$AV" \
  --paper-strains "$PEQ" "$PAV" \
  --markdown "$OUT/accuracy_table.md" --plot docs/figures/accuracy.png
