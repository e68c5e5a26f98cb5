#!/usr/bin/env bash
# The systematics of the headline curve (issue 28, item 4): how much the
# difference mu(2) - mu(1) (and mu(1.05) - mu(1), phi(1), Z(1), N1(2)) moves
# when one condition of the simulation changes. Measured at one inertial
# number, I = 10^-2.5, from fresh packings, so that every condition starts
# alike and no chain's parent state is needed (docs/verdicts.md says how a
# shift measured at fixed I is carried to mu_c, and under which assumption).
#
# Every task: N = 500 (unless the condition says otherwise), automatic
# stopping to an error of mu of 0.003, averages over at least strain 5, rods
# (Q > 1) never averaged before strain 20 of their run (a fresh packing of
# rods overshoots in mu while it aligns, docs/notes/accuracy.md), spheres not
# before strain 5; at most strain 120.
#
# The study is also config/campaigns/systematics.toml, task for task (the
# same hashes, in this script's submit order; tests/integration/campaign_file.sh
# checks it): `rodflow campaign plan|run|status FILE --db DB`
# (docs/guide/campaign-files.md#the-systematics). This script stays for the
# run in progress and is to be retired once it has finished.
#
# Usage: scripts/systematics.sh submit            queue every condition's tasks (in the order below)
#        scripts/systematics.sh run [--commit]    run them (one core, nice), export after each task
#                                                 (--commit, or `touch $OUT/commit` later: git commit the CSV)
#        scripts/systematics.sh table             the shifts against the baseline, from the data
#                                                 (and docs/data/systematics-protocol.csv and
#                                                 -damping.csv where they exist), written to
#                                                 docs/systematics.md
# One condition alone (a row of the table, with the base it is held against):
#   ONLY="restitution 0.3" scripts/systematics.sh run
# Environment: RODFLOW (the binary; default: a copy of build/jobrunner/rodflow
#   frozen in $OUT/bin on first use, so that every result comes from one build),
#   OUT (default systematics/), NICE (default 19), CPU (default 1: taskset).
set -euo pipefail
cd "$(dirname "$0")/.."
CMD="${1:-table}"
shift || true
# shellcheck source=scripts/queue_loop.sh
. scripts/queue_loop.sh
parse_commit_option systematics.sh "$@"
OUT="${OUT:-systematics}"
NICE="${NICE:-19}"
CPU="${CPU:-1}"
DATA=docs/data/systematics.csv
DB="$OUT/systematics.db"
mkdir -p "$OUT/bin"
if [ -z "${RODFLOW:-}" ]; then
  if [ ! -x "$OUT/bin/rodflow" ]; then
    scripts/setup.sh build >/dev/null
    cp build/jobrunner/rodflow "$OUT/bin/rodflow"
    git rev-parse HEAD > "$OUT/bin/commit"
  fi
  RODFLOW="$OUT/bin/rodflow"
fi
R="$RODFLOW"
LOG10I=-2.5
SEEDS=1,2
COMMON=(--particles 500 --target-error 0.003 --target-quantity mu --strain-average 5
        --strain-max 120)

# One condition: a name (for the table), the Q it runs, and its options.
# The order is the order of work: the baseline first, then the effects the
# paper names (restitution, time step), then the controller and the size.
CONDITIONS=(
  "base|1,2|"
  "restitution 0.3|1,2|--restitution 0.3"
  "restitution 0.7|1,2|--restitution 0.7"
  "dt t_c/200|2|--dt-fraction 0.005"
  "controller gain x0.5|2|--controller-gain 0.5"
  "controller gain x2|2|--controller-gain 2"
  "base Q=1.05|1.05|"
  "restitution 0.3 Q=1.05|1.05|--restitution 0.3"
  "restitution 0.7 Q=1.05|1.05|--restitution 0.7"
  "N=2000|1,2|--particles 2000"
)

submit_condition() {  # submit_condition QLIST OPTIONS...
  local qs="$1"; shift
  local q
  for q in ${qs//,/ }; do
    local wait=5
    [ "$q" != 1 ] && wait=20
    # shellcheck disable=SC2068
    "$R" submit --db "$DB" --q "$q" --log10-inertial="$LOG10I" --seeds "$SEEDS" "${COMMON[@]}" \
      --strain-steady-min "$wait" $@
  done
}

# ONLY names a condition, or nothing is submitted.
if [ -n "${ONLY:-}" ]; then
  found=0
  for c in "${CONDITIONS[@]}"; do [ "${c%%|*}" = "$ONLY" ] && found=1; done
  if [ "$found" = 0 ]; then
    echo "systematics.sh: ONLY='$ONLY' names no condition; allowed:" >&2
    for c in "${CONDITIONS[@]}"; do echo "  ${c%%|*}" >&2; done
    exit 2
  fi
fi

submit_all() {
  local c name qs opts
  for c in "${CONDITIONS[@]}"; do
    IFS='|' read -r name qs opts <<< "$c"
    if [ -n "${ONLY:-}" ] && [ "$name" != base ] && [ "$name" != "base Q=1.05" ] &&
       [ "$name" != "$ONLY" ]; then
      continue
    fi
    echo "# $name"
    # shellcheck disable=SC2086
    submit_condition "$qs" $opts
  done
}

case "$CMD" in
  submit)
    [ -f "$DATA" ] && "$R" import-results --db "$DB" "$DATA"
    submit_all | tee -a "$OUT/submit.log" | grep -v '^Q '
    "$R" status --db "$DB" | head -3
    ;;
  run)
    [ -f "$DATA" ] && "$R" import-results --db "$DB" "$DATA"
    submit_all > "$OUT/submit.log"
    while [ "$(queue_left)" -gt 0 ]; do
      nice -n "$NICE" taskset -c "$CPU" "$R" worker --db "$DB" --workdir "$OUT/work" --max-tasks 1 \
        --until-empty --quiet --checkpoint-minutes 10 || true
      export_data "$DATA"
      # --commit, or a file $OUT/commit made while it runs, turns the commits on.
      if [ "$COMMIT" = 1 ] || [ -e "$OUT/commit" ]; then
        commit_data "systematics data" "$DATA"
      fi
      stop_if_failed systematics.sh
    done
    "$R" status --db "$DB"
    ;;
  table)
    [ -f "$DATA" ] && "$R" import-results --db "$DB" "$DATA" >/dev/null
    # The conditions of the other systematics files (item 4a's fixed protocol, 4e's
    # damping) are imported beside this study's, into a copy of its database, so
    # that the loop's own export stays its own. The import needs a build that knows
    # their parameters (RODFLOW_IMPORT, default build/jobrunner/rodflow).
    TABLE_DB="$OUT/table.db"
    rm -f "$TABLE_DB" "$TABLE_DB-wal" "$TABLE_DB-shm"
    sqlite3 "$DB" ".backup '$TABLE_DB'"
    IMPORT_R="${RODFLOW_IMPORT:-build/jobrunner/rodflow}"
    with=()
    for f in ${EXTRA_DATA:-docs/data/systematics-protocol.csv docs/data/systematics-damping.csv}; do
      [ -f "$f" ] || continue
      if [ ! -x "$IMPORT_R" ]; then
        echo "systematics.sh: $f not in the table: no build to import it ($IMPORT_R; scripts/setup.sh)" >&2
        continue
      fi
      "$IMPORT_R" import-results --db "$TABLE_DB" "$f" > /dev/null
      with+=(--with "$f")
    done
    /usr/bin/python3 scripts/systematics_table.py --db "$TABLE_DB" --name "$DB" "${with[@]}" \
      --out "$OUT/runs.md"
    RODFLOW="$R" scripts/fit_systematics.sh --out "$OUT/fits.md"
    { cat "$OUT/runs.md"
      printf '\n## The fit (item 4g): the committed paper campaign under each fit\n\n'
      printf 'Written by `scripts/fit_systematics.sh` (one `rodflow aggregate` per row on a copy of '
      printf 'the campaign database; nothing is run). chi2/dof above 3 is flagged.\n\n'
      cat "$OUT/fits.md"; } > docs/systematics.md
    echo "systematics.sh: docs/systematics.md written"
    ;;
  *) echo "systematics.sh: command '$CMD' is not allowed: submit, run or table" >&2; exit 2 ;;
esac
