#!/usr/bin/env bash
# The paper's campaign at the paper's protocol window (issue 11): N = 500,
# Q in {1, 1.01, 1.02, 1.05, 1.1, 1.2, 1.5, 2, 2.5, 3} (and 4), I from 10^-2 down to
# 10^-3.5, warm-start chains from the highest I, automatic stopping (the
# steady state found from the time series, averages until the error of mu is
# at most 0.003, at least strain 2, at most strain 40), dissipation maps for
# the rods. Resumable across machines: finished results are committed as
# docs/data/paper-campaign.csv (with their provenance) and imported first, so
# a rerun anywhere skips what is done.
#
# Usage: scripts/paper_campaign.sh plan            expected CPU-hours of what is left
#        scripts/paper_campaign.sh submit          queue the passes' tasks, run nothing
#                                                  (for workers elsewhere, or beside a run)
#        scripts/paper_campaign.sh run [--commit]  run it (one core, nice), export after
#                                                  each task (--commit: git commit the CSV)
#        scripts/paper_campaign.sh report          aggregate, figures, docs/campaign.md
# Environment: RODFLOW (the binary; default build/jobrunner/rodflow),
#   OUT (default paper-campaign/: database, work dir, logs; not in git),
#   PASSES (default "1 2 3 4 5"; 6 on request; see below), NICE (default 19).
#
# Passes, in the order they run (each pass's tasks queue after the last's):
#   1: I = 10^-2, 10^-2.5, 10^-3 for every Q (the fits need 3 points)
#   2: I = 10^-3.5 for Q = 1, 1.01, 1.05, 2, 3 (the dissipation maps' Q)
#   3: I = 10^-3.5 for the other Q
#   4: Q = 4 (the issue's "add 4 if the budget allows": the paper's turn of
#      N1, N2, phi, Z beyond Q ~ 2.5) at I = 10^-2, 10^-2.5, 10^-3
#   5: seeds 2 and 3 at I = 10^-2, 10^-2.5, 10^-3 (their own warm-start
#      chains; strain up to 120 for the fresh packings at 10^-2, 40 for the
#      warm starts as in passes 1-4, except Q = 3 and 4, whose chains were
#      queued with 120 throughout), Q = 3 and 4 first, then 2.5, 2, 1.5 and the
#      near-spheres: the single-run errors of long rods are too small (about
#      half the truth for the stresses at Q >= 3, docs/notes/accuracy.md; up to 3-5x
#      for phi, Z and the order at Q = 3, docs/campaign.md), and with 3
#      seeds `aggregate` takes at least the seeds' spread
#   6: (not in the default PASSES) seeds 2 and 3 at I = 10^-3.5 for
#      Q = 2.5, 2, 1.05, 1.01 and 1, the lowest point of pass 5's chains: the
#      extrapolation leans on it most. 5.2 CPU-hours by `PASSES=6 ... plan`.
#      Q = 3 and 4 are left out: their chains keep strain 120 for the warm
#      starts, and a Q = 3 point at 10^-3.5 ran to strain 40 in 3.2 CPU-hours.
# Within a pass the Q run in the order of QS below (the paper's key Q first).
# The chains' first tasks (fresh packings) run without --strain-steady-min,
# which came later: the rods' 10^-2 points may hold part of the overshoot of
# mu while the rods align (docs/notes/accuracy.md). A task's hash is that of its
# own parameters, so adding it here would rerun the first tasks alone and
# keep their chains' results: a campaign with it needs its own OUT and DATA.
set -euo pipefail
cd "$(dirname "$0")/.."
CMD="${1:-plan}"
shift || true
COMMIT=0
while [ $# -gt 0 ]; do
  case "$1" in
    --commit) COMMIT=1; shift ;;
    *) echo "paper_campaign.sh: unknown argument '$1' (allowed: --commit)" >&2; exit 2 ;;
  esac
done
OUT="${OUT:-paper-campaign}"
PASSES="${PASSES:-1 2 3 4 5}"
NICE="${NICE:-19}"
for pass in $PASSES; do
  case "$pass" in
    1|2|3|4|5|6) ;;
    *) echo "paper_campaign.sh: pass '$pass' (in PASSES) is not allowed: 1, 2, 3, 4, 5 or 6" >&2; exit 2 ;;
  esac
done
DATA=docs/data/paper-campaign.csv
MAPS=docs/data/paper-campaign-maps.json
if [ -z "${RODFLOW:-}" ]; then
  scripts/setup.sh build >/dev/null
  RODFLOW=./build/jobrunner/rodflow
fi
R="$RODFLOW"
DB="$OUT/campaign.db"
# shellcheck source=scripts/queue_loop.sh
. scripts/queue_loop.sh
QS="1 1.05 2 3 1.01 1.5 1.2 1.1 1.02 2.5"
MAP_QS_PASS2="1 1.05 2 3 1.01"
Q_PASS4=4
IS_PASS4=-2,-2.5,-3
QS_PASS5="3 4 2.5 2 1.5 1.05 1.1 1.2 1.02 1.01 1"
IS_PASS5=-2,-2.5,-3
SEEDS_PASS5=2,3
QS_PASS6="2.5 2 1.05 1.01 1"
COMMON=(--particles 500 --seeds 1 --warm-start --target-error 0.003 --target-quantity mu
        --strain-average 2 --strain-max 40)

submit_q() {  # submit_q Q LOG10I_LIST [--dry-run]
  local q="$1" is="$2"; shift 2
  local map=()
  [ "$q" != 1 ] && map=(--dissipation-map)
  "$R" submit --db "$DB" --q "$q" --log10-inertial="$is" "${COMMON[@]}" "${map[@]}" "$@"
}

submit_seeds() {  # submit_seeds Q [LOG10I_LIST] [--dry-run]: pass 5's chains (later --seeds win)
  local q="$1" is="$IS_PASS5"; shift
  case "${1:-}" in --*|"") ;; *) is="$1"; shift ;; esac
  # Q = 3 and 4 were queued (and partly run) before the warm starts' cap came
  # down to 40: their chains keep 120 throughout, so that their tasks' hashes
  # stay those of the results (a rerun elsewhere must not run them again).
  local warm_cap=(--strain-max-warm 40)
  case "$q" in 3|4) warm_cap=() ;; esac
  submit_q "$q" "$is" --seeds "$SEEDS_PASS5" --strain-max 120 "${warm_cap[@]}" "$@"
}

submit_passes() {  # submit_passes [--dry-run]
  for pass in $PASSES; do
    case "$pass" in
      1) for q in $QS; do submit_q "$q" -2,-2.5,-3 "$@"; done ;;
      2) for q in $MAP_QS_PASS2; do submit_q "$q" -2,-2.5,-3,-3.5 "$@"; done ;;
      3) for q in $QS; do
           case " $MAP_QS_PASS2 " in *" $q "*) continue ;; esac
           submit_q "$q" -2,-2.5,-3,-3.5 "$@"
         done ;;
      4) submit_q "$Q_PASS4" "$IS_PASS4" "$@" ;;
      5) for q in $QS_PASS5; do submit_seeds "$q" "$@"; done ;;
      6) for q in $QS_PASS6; do submit_seeds "$q" "$IS_PASS5,-3.5" "$@"; done ;;
      *) echo "paper_campaign.sh: pass '$pass' is not allowed: 1, 2, 3, 4, 5 or 6" >&2; exit 2 ;;
    esac
  done
}

# A run that found no steady state within strain 40 (stop_reason
# max_strain_not_steady; aggregate leaves it out) is run again from a fresh
# packing with up to strain 120: same point, its own task.
submit_repairs() {
  sqlite3 -batch -noheader -separator ' ' "$DB" "
    select t.q, t.inertial_number from results r join tasks t on t.id = r.task_id
    where r.stop_reason = 'max_strain_not_steady' and json_extract(t.params_json, '$.strain_max') < 120" |
  while read -r q inertial; do
    local map=()
    [ "$q" != 1 ] && [ "$q" != 1.0 ] && map=(--dissipation-map)
    "$R" submit --db "$DB" --q "$q" --inertial "$inertial" --particles 500 --seeds 1 \
      --target-error 0.003 --target-quantity mu --strain-average 2 --strain-max 120 "${map[@]}" "$@"
  done
}

mkdir -p "$OUT"
case "$CMD" in
  plan)
    # The database as it would be after the import: a dry run reads it.
    [ -f "$DATA" ] && "$R" import-results --db "$DB" "$DATA" >/dev/null
    # Each Q's whole chain over the selected passes, once.
    { for q in $QS; do
      is=""
      case " $PASSES " in *" 1 "*) is="-2,-2.5,-3" ;; esac
      low=0
      case " $MAP_QS_PASS2 " in *" $q "*) case " $PASSES " in *" 2 "*) low=1 ;; esac ;;
                                 *) case " $PASSES " in *" 3 "*) low=1 ;; esac ;; esac
      [ "$low" = 1 ] && is="-2,-2.5,-3,-3.5"
      [ -n "$is" ] && submit_q "$q" "$is" --dry-run
    done
    case " $PASSES " in *" 4 "*) submit_q "$Q_PASS4" "$IS_PASS4" --dry-run ;; esac
    # Pass 6 extends pass 5's chains: with both, each chain's plan once.
    for q in $QS_PASS5; do
      is5=""; case " $PASSES " in *" 5 "*) is5="$IS_PASS5" ;; esac
      case " $PASSES " in *" 6 "*) case " $QS_PASS6 " in *" $q "*) is5="$IS_PASS5,-3.5" ;; esac ;; esac
      [ -n "$is5" ] && submit_seeds "$q" "$is5" --dry-run
    done
    } | tee "$OUT/plan.txt" | grep -v '^Q ' |
      awk '/already in the database/ {done++; next}
           /task\(s\) to run: expected/ {n += $1; cpu += $6; mx += $10; next} {print}
           END {printf "%d task(s) to run: expected %.3g CPU-hours (at most %.3g); %d already done\n", n, cpu, mx, done}'
    ;;
  run)
    [ -f "$DATA" ] && "$R" import-results --db "$DB" "$DATA"
    submit_passes > "$OUT/submit.log"
    "$R" status --db "$DB" | head -3
    while [ "$(queue_left)" -gt 0 ]; do
      nice -n "$NICE" "$R" worker --db "$DB" --workdir "$OUT/work" --max-tasks 1 --until-empty \
        --quiet --checkpoint-minutes 10 || true
      export_data "$DATA"
      # The maps' rings and theta distributions, for reports on machines
      # without this machine's HDF5 files.
      /usr/bin/python3 scripts/campaign_report.py --db "$DB" --workdir "$OUT/work" \
        --maps-data "$MAPS" --maps-only ||
        echo "paper_campaign.sh: $MAPS not brought up to date (above)" >&2
      submit_repairs >> "$OUT/submit.log"
      if [ "$COMMIT" = 1 ]; then commit_data "paper campaign data" "$DATA" "$MAPS"; fi
      stop_if_failed paper_campaign.sh
    done
    "$R" status --db "$DB"
    ;;
  submit)
    [ -f "$DATA" ] && "$R" import-results --db "$DB" "$DATA"
    submit_passes | tee -a "$OUT/submit.log" | grep -v '^Q ' | tail -n 40
    "$R" status --db "$DB" | head -3
    ;;
  report)
    [ -f "$DATA" ] && "$R" import-results --db "$DB" "$DATA" >/dev/null
    "$R" aggregate --db "$DB" --i-min 3.1e-4 --i-max 1.01e-2 --alpha 0.4 --alpha-z 0.5 |
      tee "$OUT/curves.txt"
    mkdir -p docs/figures/paper
    # `rodflow plot`'s script, with the committed maps' data for the tasks whose
    # HDF5 files are on another machine.
    /usr/bin/python3 scripts/plot_campaign.py --db "$DB" --out docs/figures/paper \
      --workdir "$OUT/work" --maps-data "$MAPS"
    remaining=$("$R" status --db "$DB" |
      sed -n 's/^remaining: \(.*\); ETA.*/\1/p; s/^remaining: \([^;]*\)$/\1/p') || remaining=""
    /usr/bin/python3 scripts/campaign_report.py --db "$DB" --out docs/campaign.md \
      --workdir "$OUT/work" --maps-data "$MAPS" \
      ${remaining:+--remaining "$remaining"}
    ;;
  *) echo "paper_campaign.sh: command '$CMD' is not allowed: plan, submit, run or report" >&2; exit 2 ;;
esac
