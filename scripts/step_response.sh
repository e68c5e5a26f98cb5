#!/usr/bin/env bash
# The response of the flow to a step in I (issue 28, floor 2a): how many
# strains a warm start needs before its averages may begin. For each Q and
# seed, a parent sheared at I = 10^-2 from a fresh packing (strain 25, then 5
# averaged: rods have aligned) and a child warm-started from the parent's
# final state at I = 10^-2.5 (the campaign's step of half a decade down),
# sampled from the step on (strain-equilibrate-warm 0, strain 8 averaged,
# a sample every strain 0.02; the parent averages over strain 8 too). scripts/step_response.py fits the seeds' mean
# series of mu, phi, Z and S with y(g) = y_inf + A exp(-g / g_r) and writes
# the relaxation strains g_r to docs/step-response.md; the campaign's floor
# for warm starts is a few of them (docs/verdicts.md).
#
# Usage: scripts/step_response.sh run [--commit]   run what is left (nice), then fit
#        scripts/step_response.sh fit              fit what has run
# Environment: RODFLOW (default build/jobrunner/rodflow), OUT (default
#   step-response/: database, work dir; not in git), QS (default "2 1 1.05 3"),
#   SEEDS (default 1,2,3), NICE (default 19), CPU (default: any).
set -euo pipefail
cd "$(dirname "$0")/.."
CMD="${1:-fit}"
shift || true
# shellcheck source=scripts/queue_loop.sh
. scripts/queue_loop.sh
parse_commit_option step_response.sh "$@"
R="${RODFLOW:-build/jobrunner/rodflow}"
OUT="${OUT:-step-response}"
QS="${QS:-2 1 1.05 3}"
SEEDS="${SEEDS:-1,2,3}"
NICE="${NICE:-19}"
# (PARTICLES, PREP, AVERAGE: 500, 25, 8; smaller only to try the script.)
PARTICLES="${PARTICLES:-500}"
PREP="${PREP:-25}"
AVERAGE="${AVERAGE:-8}"
DB="$OUT/step.db"
DATA=docs/data/step-response.csv
mkdir -p "$OUT"
TASKSET=()
[ -n "${CPU:-}" ] && TASKSET=(taskset -c "$CPU")

fit() {
  /usr/bin/python3 scripts/step_response.py --db "$DB" --workdir "$OUT/work" \
    --series docs/data/step-response-series.csv --out docs/step-response.md
}

case "$CMD" in
  run)
    for q in $QS; do
      "$R" submit --db "$DB" --q "$q" --log10-inertial=-2,-2.5 --seeds "$SEEDS" \
        --particles "$PARTICLES" --warm-start --strain-equilibrate "$PREP" \
        --strain-equilibrate-warm 0 --strain-average "$AVERAGE" --sample-strain 0.02 > /dev/null
    done
    # One task at a time, the fit after each, so that a kill loses nothing.
    while [ "$(queue_left)" -gt 0 ]; do
      nice -n "$NICE" "${TASKSET[@]}" "$R" worker --db "$DB" --workdir "$OUT/work" --until-empty \
        --max-tasks 1 --quiet --checkpoint-minutes 10 || true
      export_data "$DATA"
      fit
      if [ "$COMMIT" = 1 ]; then
        commit_data "step response data" "$DATA" docs/step-response.md docs/data/step-response-series.csv
      fi
      stop_if_failed step_response.sh
    done
    ;;
  fit) fit ;;
  *) echo "step_response.sh: command '$CMD' is not allowed: run or fit" >&2; exit 2 ;;
esac
