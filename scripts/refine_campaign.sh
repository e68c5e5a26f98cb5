#!/usr/bin/env bash
# Refines a campaign toward a target error of a quasi-static value: rodflow
# refine (new seeds where they reduce the error of y_c most per CPU second),
# then workers until the queue is empty, again, until every Q is at the target
# or the CPU budget is spent. Then aggregate.
# Usage: scripts/refine_campaign.sh DB WORKDIR TARGET [BUDGET_CPU_HOURS] [WORKERS] [-- refine options]
#   e.g. scripts/refine_campaign.sh campaign.db work 0.005 20 2 -- --quantity mu --i-min 1e-3
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: refine_campaign.sh DB WORKDIR TARGET [BUDGET_CPU_HOURS] [WORKERS] [-- refine options]" >&2
  exit 2
fi
DB="$1" WORK="$2" TARGET="$3"
BUDGET="${4:-0}" WORKERS="${5:-1}"
shift $(( $# < 5 ? $# : 5 ))
[ "${1:-}" = "--" ] && shift
R="${RODFLOW:-$(dirname "$0")/../build/jobrunner/rodflow}"
if ! [[ "$WORKERS" =~ ^[1-9][0-9]*$ ]]; then
  echo "refine_campaign.sh: WORKERS '$WORKERS' is not allowed: a positive integer" >&2
  exit 2
fi
round=0
while true; do
  for _ in $(seq "$WORKERS"); do
    "$R" worker --db "$DB" --workdir "$WORK" --until-empty --quiet &
  done
  wait
  round=$((round + 1))
  out=$("$R" refine --db "$DB" --target-error-quasistatic "$TARGET" --cpu-budget-hours "$BUDGET" "$@")
  echo "round $round:"
  echo "$out"
  grep -q "^submitted [1-9]" <<< "$out" || break
done
# The fit range and alpha of the refinement, for aggregate too.
agg=()
while [ $# -gt 0 ]; do
  case "$1" in
    --i-min|--i-max|--alpha) agg+=("$1" "$2"); shift 2 ;;
    *) shift ;;
  esac
done
"$R" aggregate --db "$DB" "${agg[@]}"
