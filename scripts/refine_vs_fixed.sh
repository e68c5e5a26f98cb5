#!/usr/bin/env bash
# Issue 11 item 3 measured: the CPU that reaches a given error of mu_c with
# (a) the paper's fixed protocol (warm-start chains, strain 25 / 10 + 5),
#     seeds added at every I point alike until the error is reached, and
# (b) automatic stopping per point (error of mu 0.006) for a first pass,
#     then `rodflow refine` toward the same target.
# Small: N = 250, I = 10^-1, 10^-1.5, 10^-2 (fits with alpha = 0.4 over that
# range). Both are judged by the error of mu_c that `rodflow aggregate`
# reports (its seed rule, its calibration of single runs by the seeds'
# spread, its sqrt(chi2/dof) scaling), read from its curves table: the fixed
# protocol's first k seeds on a copy of its database, k = 1..6.
# STEADY_MIN > 0 gives the automatic protocol's fresh packings (its first
# pass's I = 10^-1 and refine's new seeds) --strain-steady-min STEADY_MIN.
# WORKERS (default 1): workers for each queue (CPU seconds are the tasks' own).
# Usage: [Q=1] [TARGET=0.004] [STEADY_MIN=0] [WORKERS=1] scripts/refine_vs_fixed.sh [OUTDIR]
#   (default refine-vs-fixed/). Spheres (Q = 1, target 0.004): about 7 CPU-minutes;
#   Q = 2 (target 0.005): about 14.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-refine-vs-fixed}"
R="${RODFLOW:-./build/jobrunner/rodflow}"
Q="${Q:-1}"
TARGET="${TARGET:-0.004}"
STEADY_MIN="${STEADY_MIN:-0}"
WORKERS="${WORKERS:-1}"
if ! [[ "$WORKERS" =~ ^[1-9][0-9]*$ ]]; then
  echo "refine_vs_fixed.sh: WORKERS '$WORKERS' is not allowed: a positive integer" >&2
  exit 2
fi
AUTO=(--target-error 0.006 --strain-average 1 --strain-max 30)
if awk -v m="$STEADY_MIN" 'BEGIN {exit !(m > 0)}'; then AUTO+=(--strain-steady-min "$STEADY_MIN"); fi
RANGE=(--i-min 0.0099 --i-max 0.101 --alpha 0.4)
COMMON=(--q "$Q" --log10-inertial=-1,-1.5,-2 --particles 250 --warm-start)
mkdir -p "$OUT"
# (a) fixed protocol, 6 seeds at every point (the evaluation takes the first k).
"$R" submit --db "$OUT/fixed.db" "${COMMON[@]}" --seeds 1,2,3,4,5,6 --strain-equilibrate 25 \
  --strain-average 5 --strain-equilibrate-warm 10 > /dev/null
pids=()
for _ in $(seq "$WORKERS"); do
  nice -n 19 "$R" worker --db "$OUT/fixed.db" --workdir "$OUT/work-fixed" --until-empty --quiet &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid"; done  # a failed worker stops the script (set -e)
# (b) automatic stopping, then refine.
"$R" submit --db "$OUT/refine.db" "${COMMON[@]}" --seeds 1 "${AUTO[@]}" > /dev/null
RODFLOW="$R" nice -n 19 scripts/refine_campaign.sh "$OUT/refine.db" "$OUT/work-refine" "$TARGET" 0 \
  "$WORKERS" \
  -- "${RANGE[@]}" | tee "$OUT/refine.log"
# aggregate's mu_c, its error, that error without the sqrt(chi2/dof) factor
# (what the points' error bars alone give; 1 dof with 3 points makes the
# factor noisy), chi2/dof and the tasks' CPU, of a database whose results of
# seeds above K are removed (on a copy): "VALUE ERROR PROPAGATED CHI2 CPU SEEDS".
evaluate() {  # evaluate DB K
  local copy="$OUT/eval.db" log="$OUT/aggregate-$(basename "$1" .db)-$2.txt"
  rm -f "$copy"
  sqlite3 "$1" ".backup $copy"
  sqlite3 "$copy" "delete from results where task_id in (select id from tasks where seed > $2)"
  "$R" aggregate --db "$copy" "${RANGE[@]}" > "$log"
  local row
  row=$(sqlite3 -separator ' ' "$copy" "
    select c.value, c.error, c.error / max(1.0, sqrt(c.reduced_chi2)), c.reduced_chi2,
           (select sum(cpu_seconds) from results),
           (select group_concat(n || ' at I = ' || printf('%.3g', i), ', ') from
              (select t.inertial as i, count(*) as n from results r join tasks t
                 on t.id = r.task_id group by t.inertial order by t.inertial desc))
    from curves c where c.quantity = 'mu' and c.fit = 'fixed' and abs(c.q - $Q) < 1e-9")
  if [ -z "$row" ]; then
    echo "refine_vs_fixed.sh: no fit of mu for Q = $Q in $1 with seeds <= $2 (above)" >&2
    cat "$log" >&2
    return 1
  fi
  echo "$row"
}
{
  echo "Q = $Q, N = 250, target error of mu_c $TARGET (aggregate's error), strain-steady-min $STEADY_MIN"
  echo
  echo "| protocol | seeds per point | mu_c | error of mu_c | without the chi2 factor | chi2/dof | CPU s |"
  echo "|---|---|---|---|---|---|---|"
  fixed_cpu=""
  for k in 1 2 3 4 5 6; do
    row=$(evaluate "$OUT/fixed.db" "$k")
    read -r value err prop chi2 cpu _ <<< "$row"
    printf '| fixed 25/10 + 5, uniform | %d | %.4f | %.4f | %.4f | %.2f | %.0f |\n' \
      "$k" "$value" "$err" "$prop" "$chi2" "$cpu"
    if [ -z "$fixed_cpu" ] && awk -v e="$err" -v t="$TARGET" 'BEGIN {exit !(e <= t)}'; then
      fixed_cpu="$cpu"
    fi
  done
  row=$(evaluate "$OUT/refine.db" 1000)
  read -r value err prop chi2 cpu seeds <<< "$row"
  printf '| automatic stopping + refine | %s | %.4f | %.4f | %.4f | %.2f | %.0f |\n' \
    "$seeds" "$value" "$err" "$prop" "$chi2" "$cpu"
  echo
  if [ -n "$fixed_cpu" ]; then
    awk -v t="$TARGET" -v f="$fixed_cpu" -v r="$cpu" -v e="$err" 'BEGIN {
      printf "Target %.3g: fixed protocol %.0f CPU s, refine %.0f CPU s (error %.4f): %.2fx less CPU\n",
             t, f, r, e, f / r}'
  else
    echo "Target $TARGET not reached by the fixed protocol with 6 seeds per point"
  fi
} | tee "$OUT/table.md"
