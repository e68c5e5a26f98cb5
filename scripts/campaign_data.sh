#!/usr/bin/env bash
# A campaign file run with its data kept in git (issue 30): the steps around
# `rodflow campaign` that are this repository's, not the tool's.
#
# Usage: scripts/campaign_data.sh run FILE [--commit] [campaign run options...]
#          `rodflow campaign run FILE` on one worker at nice 19, stopping at the
#          first failed task (--stop-on-failure); after each task (--after-task)
#          the dissipation maps' rings and theta distributions of the tasks here
#          are written to the maps data beside the file's data (DATA.csv ->
#          DATA-maps.json), for reports on machines without the HDF5 files, and
#          with --commit the data file and the maps data are committed.
#          More options (--workers 2, --passes all, ...) go to campaign run.
#        scripts/campaign_data.sh report FILE [--markdown PATH] [--figures DIR]
#            [--reference CSV]
#          `rodflow campaign report FILE` (the file's fit window, its page in
#          OUT/report.html), the figures of scripts/plot_campaign.py (default
#          docs/figures/paper) and the Markdown report against the paper of
#          scripts/campaign_report.py (default docs/campaign.md). A file with
#          friction (mu_p > 0 in a block) gets scripts/friction_report.py's
#          page instead (default docs/friction-study.md, figures
#          docs/figures/friction, with the page's own friction_curves.png:
#          mu_c(Q) per mu_p beside the reference), from the committed data and
#          --reference (a results CSV beside it, e.g. the frictionless
#          docs/data/paper-campaign-defended.csv).
# Planning, queueing and progress are `rodflow campaign plan|submit|status FILE
# --db OUT/campaign.db` (docs/guide/campaign-files.md).
# Environment: RODFLOW (the binary; default build/jobrunner/rodflow, built),
#   OUT (the database campaign.db, the workers' work/ and the page; default:
#   the data file's name without .csv, e.g. paper-campaign/; not in git),
#   NICE (default 19).
set -euo pipefail
cd "$(dirname "$0")/.."
usage() {
  echo "usage: scripts/campaign_data.sh run FILE [--commit] [campaign run options...]" >&2
  echo "       scripts/campaign_data.sh report FILE [--markdown PATH] [--figures DIR] [--reference CSV]" >&2
  exit 2
}

# after-task: what `campaign run --after-task` calls (its RODFLOW_* variables set).
if [ "${1:-}" = after-task ]; then
  DB="$RODFLOW_DB"
  MAPS="${RODFLOW_DATA%.csv}-maps.json"
  /usr/bin/python3 scripts/campaign_report.py --campaign "$RODFLOW_CAMPAIGN" --db "$DB" \
    --workdir "$RODFLOW_WORKDIR" --maps-data "$MAPS" --maps-only ||
    echo "campaign_data.sh: $MAPS not brought up to date (above)" >&2
  if [ "${CAMPAIGN_DATA_COMMIT:-0}" = 1 ]; then
    # shellcheck source=scripts/queue_loop.sh
    . scripts/queue_loop.sh
    paths=("$RODFLOW_DATA")
    [ -f "$MAPS" ] && paths+=("$MAPS")
    commit_data "$CAMPAIGN_DATA_NAME data" "${paths[@]}"
  fi
  exit 0
fi

[ $# -ge 2 ] || usage
CMD="$1"
FILE="$2"
shift 2
[ -f "$FILE" ] || { echo "campaign_data.sh: campaign file '$FILE' does not exist" >&2; exit 2; }
# The file's name and data key (relative to the file), as rodflow reads them.
read -r NAME FRICTIONAL DATA < <(/usr/bin/python3 -c '
import sys
sys.path.insert(0, "scripts")
from campaign_file import Campaign
c = Campaign(sys.argv[1])
print(c.name, int(c.frictional()), c.data)' "$FILE")
if [ -z "${DATA:-}" ]; then
  echo "campaign_data.sh: campaign file '$FILE' names no data file (its data key)" >&2
  exit 2
fi
DATA="$(realpath --relative-to=. "$DATA")"
MAPS="${DATA%.csv}-maps.json"
OUT="${OUT:-$(basename "${DATA%.csv}")}"
NICE="${NICE:-19}"
if [ -z "${RODFLOW:-}" ]; then
  scripts/setup.sh build >/dev/null
  RODFLOW=./build/jobrunner/rodflow
fi
R="$RODFLOW"
DB="$OUT/campaign.db"
mkdir -p "$OUT"

case "$CMD" in
  run)
    export CAMPAIGN_DATA_COMMIT=0 CAMPAIGN_DATA_NAME="$NAME"
    args=()
    for a in "$@"; do
      if [ "$a" = --commit ]; then CAMPAIGN_DATA_COMMIT=1; else args+=("$a"); fi
    done
    nice -n "$NICE" "$R" campaign run "$FILE" --db "$DB" --workdir "$OUT/work" \
      --stop-on-failure --after-task "scripts/campaign_data.sh after-task" "${args[@]}"
    ;;
  report)
    MD=docs/campaign.md
    FIGURES=docs/figures/paper
    if [ "$FRICTIONAL" = 1 ]; then
      MD=docs/friction-study.md
      FIGURES=docs/figures/friction
    fi
    REFERENCE=()
    while [ $# -gt 0 ]; do
      case "$1" in
        --markdown) MD="$2"; shift 2 ;;
        --figures) FIGURES="$2"; shift 2 ;;
        --reference)
          [ -f "$2" ] || { echo "campaign_data.sh report: --reference '$2' does not exist" >&2; exit 2; }
          REFERENCE+=(--with "$2"); shift 2 ;;
        *) echo "campaign_data.sh report: unknown argument '$1' (allowed: --markdown, --figures, --reference)" >&2
           exit 2 ;;
      esac
    done
    "$R" campaign import "$FILE" --db "$DB" > /dev/null  # creates the database on a fresh clone
    work=()
    [ -d "$OUT/work" ] && work=(--workdir "$OUT/work")
    "$R" campaign report "$FILE" --db "$DB" --out "$OUT/report.html" --force "${work[@]}" |
      tee "$OUT/curves.txt"
    mkdir -p "$FIGURES"
    # `rodflow plot`'s script, with the committed maps' data for the tasks whose
    # HDF5 files are on another machine.
    /usr/bin/python3 scripts/plot_campaign.py --db "$DB" --out "$FIGURES" \
      --workdir "$OUT/work" --maps-data "$MAPS"
    if [ "$FRICTIONAL" = 1 ]; then
      /usr/bin/python3 scripts/friction_report.py --campaign "$FILE" "${REFERENCE[@]}" \
        --rodflow "$R" --out "$MD" --figure "$FIGURES/friction_curves.png"
      exit 0
    fi
    remaining=$("$R" status --db "$DB" |
      sed -n 's/^remaining: \(.*\); ETA.*/\1/p; s/^remaining: \([^;]*\)$/\1/p') || remaining=""
    /usr/bin/python3 scripts/campaign_report.py --campaign "$FILE" --db "$DB" --out "$MD" \
      --workdir "$OUT/work" --maps-data "$MAPS" --figures-rel \
      "$(realpath --relative-to="$(dirname "$MD")" "$FIGURES")" \
      ${remaining:+--remaining "$remaining"}
    ;;
  *) usage ;;
esac
