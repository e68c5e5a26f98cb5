#!/usr/bin/env bash
# Integration test: a small real campaign -> rodflow aggregate -> curves
# table and views -> rodflow plot makes non-empty figures.
# Usage: aggregate_plot.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
SCRIPTS="$(cd "$(dirname "$0")/../../scripts" 2>/dev/null && pwd || true)"
TMP="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$TMP"' EXIT
cd "$TMP"

SMALL=(--particles 120 --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02)
"$RODFLOW" submit --db c.db --q 1,1.5 --inertial 0.2,0.1,0.05,0.025 --seeds 1 "${SMALL[@]}" > /dev/null
"$RODFLOW" submit --db c.db --q 1 --inertial 0.2 --seeds 2 "${SMALL[@]}" > /dev/null
"$RODFLOW" submit --db c.db --q 2 --inertial 0.2,0.1 --seeds 1 "${SMALL[@]}" --particles 200 \
  --dissipation-map > /dev/null
"$RODFLOW" worker --db c.db --workdir w --until-empty --quiet &
"$RODFLOW" worker --db c.db --workdir w --until-empty --quiet &
wait
out2="w/task-$(sql c.db "select max(id) from tasks where q = 2")/output.h5"
check "dissipation map stored in the task's HDF5 file" \
  bash -c "h5dump -H '$out2' 2>/dev/null | grep -q 'power_density' || ! command -v h5dump >/dev/null"
check "campaign done" test "$(sql c.db "select count(*) from tasks where state='done'")" = 11

# Seeds of the same (Q, I) are combined in the view.
check "view averages seeds" test \
  "$(sql c.db "select seeds from results_by_point where q = 1 and inertial = 0.2")" = 2
"$RODFLOW" aggregate --db c.db --i-min 0.02 --i-max 0.3 > agg.out 2>&1
rc=$?
check "aggregate exits 0 (got $rc)" test $rc -eq 0
for qty in mu n1 n2 phi z; do
  check "curves: fixed fit of $qty for Q = 1" test \
    "$(sql c.db "select count(*) from curves where q = 1 and quantity = '$qty' and fit = 'fixed'")" = 1
done
check "curves: free-alpha fit beside the fixed one" test \
  "$(sql c.db "select count(*) from curves where q = 1.5 and quantity = 'mu' and fit = 'free'")" = 1
check "curves: Z uses alpha 0.5" test \
  "$(sql c.db "select alpha from curves where q = 1 and quantity = 'z' and fit = 'fixed'")" = 0.5
check "curves: 4 points for Q = 1" test \
  "$(sql c.db "select points from curves where q = 1 and quantity = 'mu' and fit = 'fixed'")" = 4
check "too few points: clear message" grep -q "too few points for a fit: 2 given, 3 needed" agg.out
check "too few points: no number stored" test \
  "$(sql c.db "select count(*) from curves where q = 2")" = 0
check "curves_fixed view" test "$(sql c.db "select count(*) from curves_fixed")" = 10
"$RODFLOW" aggregate --db c.db --i-min 0.5 --i-max 0.1 > bad.out 2>&1
check "bad I range rejected" test $? -eq 2

# Committed campaign data: export, import elsewhere, skip what is done.
"$RODFLOW" export-results --db c.db --out data.csv > /dev/null
check "export: a header and one row per done task" test "$(grep -c '^[0-9a-f]\{16\},' data.csv)" = 11
"$RODFLOW" import-results --db fresh.db data.csv > imp1.out
check "import: 11 new done tasks" grep -q "11 new done task(s)" imp1.out
"$RODFLOW" import-results --db fresh.db data.csv > imp2.out
check "import twice = once" grep -q "0 new done task(s), 0 waiting task(s) completed, 11 already done" imp2.out
check "imported results equal the originals" test \
  "$(sql c.db "select group_concat(mu || ' ' || mu_err || ' ' || cpu_seconds, ';') from (select r.* from results r join tasks t on t.id = r.task_id order by t.params_hash)")" = \
  "$(sql fresh.db "select group_concat(mu || ' ' || mu_err || ' ' || cpu_seconds, ';') from (select r.* from results r join tasks t on t.id = r.task_id order by t.params_hash)")"
"$RODFLOW" submit --db fresh.db --q 1,1.5 --inertial 0.2,0.1,0.05,0.025 --seeds 1 "${SMALL[@]}" > resub.out
check "submit after import adds nothing" grep -q "^0 task(s) added, 8 already present" resub.out
"$RODFLOW" aggregate --db fresh.db --i-min 0.02 --i-max 0.3 > /dev/null 2>&1
check "aggregate on imported data" test "$(sql fresh.db "select count(*) from curves_fixed")" = 10
check "warm-start parents kept" test \
  "$(sql fresh.db "select count(*) from tasks where parent_id is not null")" = \
  "$(sql c.db "select count(*) from tasks where parent_id is not null")"
# A chain continued elsewhere: the parent's result imported, its state absent.
AUTO=(--q 1 --inertial 0.2,0.1 --seeds 7 --particles 120 --sample-strain 0.02 --warm-start
      --target-error 0.05 --strain-average 0.3 --strain-max 2)
"$RODFLOW" submit --db chain.db "${AUTO[@]}" > /dev/null
"$RODFLOW" worker --db chain.db --workdir wchain --max-tasks 1 --quiet
"$RODFLOW" export-results --db chain.db --out parent.csv > /dev/null
"$RODFLOW" import-results --db moved.db parent.csv > /dev/null
"$RODFLOW" submit --db moved.db "${AUTO[@]}" > moved_submit.out
check "moved chain: only the child is new" grep -q "^1 task(s) added, 1 already present" moved_submit.out
"$RODFLOW" worker --db moved.db --workdir wmoved --until-empty --quiet 2> moved_worker.err
check "moved chain: the child did not start from a fresh packing" test \
  "$(sql moved.db "select count(*) from results r join tasks t on t.id = r.task_id where t.parent_id is not null and json_extract(r.extra_json, '$.preparation_steps') > 0")" = 0
check "moved chain: the worker recomputed the parent's state, and said so" \
  grep -rq "recomputed: mu bit-identical to its recorded result" wmoved/logs
"$RODFLOW" worker --db chain.db --workdir wchain --until-empty --quiet
check "moved chain: the child equals the chain run in one place, bit for bit" test \
  "$(sql moved.db "select printf('%.17g %.17g', mu, phi) from results r join tasks t on t.id = r.task_id where t.parent_id is not null")" = \
  "$(sql chain.db "select printf('%.17g %.17g', mu, phi) from results r join tasks t on t.id = r.task_id where t.parent_id is not null")"
# A fresh packing's wait (--strain-steady-min): the chain's first task
# only, whose hash alone changes; refine's new seeds (fresh packings) take
# it at every I.
STEADY=(--q 1 --inertial 0.2,0.1,0.05 --seeds 7 --particles 120 --sample-strain 0.01 --warm-start
        --target-error 0.05 --strain-average 0.3 --strain-max 3 --strain-max-warm 2.5)
"$RODFLOW" submit --db steady.db "${STEADY[@]}" --strain-steady-min 0.5 > /dev/null
"$RODFLOW" submit --db nowait.db "${STEADY[@]}" > /dev/null
check "strain-steady-min: on the chain's first task only" test \
  "$(sql steady.db "select group_concat(coalesce(json_extract(params_json, '$.strain_steady_min'), 0), ' ') from (select * from tasks order by id)")" = "0.5 0 0"
check "strain-steady-min: the first task's hash changes, the others' do not" test \
  "$(sql steady.db "attach 'nowait.db' as n; select group_concat(t.params_hash = u.params_hash, ' ') from (select * from tasks order by id) t join n.tasks u on u.id = t.id")" = "0 1 1"
check "strain-steady-min: the chained tasks' parameters as without it" test \
  "$(sql steady.db "select group_concat(params_json, '|') from tasks where parent_id is not null")" = \
  "$(sql nowait.db "select group_concat(params_json, '|') from tasks where parent_id is not null")"
"$RODFLOW" worker --db steady.db --workdir wsteady --until-empty --quiet
check "strain-steady-min: the averages begin after it" test \
  "$(sql steady.db "select count(*) from results r join tasks t on t.id = r.task_id where t.parent_id is null and r.strain_steady >= 0.5 and r.stop_reason = 'target_error'")" = 1
"$RODFLOW" refine --db steady.db --target-error-quasistatic 1e-5 --i-min 0.04 --i-max 0.3 \
  --max-seeds 2 > refine_steady.out
check "strain-steady-min: refine's new seeds (3) wait too, with the first task's strain cap" test \
  "$(sql steady.db "select count(*) from tasks where state = 'queued' and parent_id is null and json_extract(params_json, '$.strain_steady_min') = 0.5 and json_extract(params_json, '$.strain_max') = 3")" = 3
n_fresh=$(sql fresh.db "select count(*) from tasks")
"$RODFLOW" refine --db fresh.db --target-error-quasistatic 1e-5 --i-min 0.02 --i-max 0.3 \
  --strain-steady-min 5 > refine_fixed_wait.out 2>&1
rc=$?
check "strain-steady-min: refine refuses it for fixed-protocol tasks (exit $rc)" \
  grep -q "strain-steady-min is not allowed: the tasks at Q = 1, I = .* use the fixed protocol" refine_fixed_wait.out
check "strain-steady-min: and submits nothing" test "$(sql fresh.db "select count(*) from tasks")" = "$n_fresh"
"$RODFLOW" refine --db steady.db --target-error-quasistatic 1e-5 --strain-steady-min -2 > refine_steady_bad.out 2>&1
check "strain-steady-min: refine refuses a negative one (exit $?)" \
  grep -q "strain-steady-min = -2.* is not allowed: a shear strain >= 0" refine_steady_bad.out
# A row whose parameters do not match its hash is refused, and nothing is written.
sed '2s/""particles"": 120/""particles"": 121/' data.csv > edited.csv
"$RODFLOW" import-results --db other.db edited.csv > edited.out 2>&1
rc=$?
check "edited row refused with exit 2 (got $rc)" test $rc -eq 2
check "edited row: message names the row" grep -q "row 2: params_hash .* does not match" edited.out
check "edited row: nothing written" test ! -e other.db
# Cut 10 bytes into the fourth line (a cut at a fixed byte count could land
# on a line end and leave a valid shorter file).
head -c $(($(head -3 data.csv | wc -c) + 10)) data.csv > truncated.csv
"$RODFLOW" import-results --db other.db truncated.csv > trunc.out 2>&1
check "truncated file refused (exit $?)" grep -q "unterminated quoted field\|fields, the header\|no end of line" trunc.out
# A cut inside the last field of the last row: refused too.
head -c -3 data.csv > cut_last.csv
"$RODFLOW" import-results --db other.db cut_last.csv > cut_last.out 2>&1
check "last field cut: refused (exit $?)" grep -q "no end of line (file truncated?)" cut_last.out
# The plan: expected CPU per task, the finished tasks calibrating the speed; nothing written.
"$RODFLOW" submit --db c.db --q 1,1.5 --inertial 0.2,0.01 --seeds 1 "${SMALL[@]}" --dry-run > plan.out
check "dry run: present task marked" grep -q "already in the database" plan.out
check "dry run: calibrated on finished tasks" grep -q "measured (" plan.out
check "dry run: total" grep -q "2 task(s) to run: expected" plan.out
check "dry run writes nothing" test "$(sql c.db "select count(*) from tasks")" = 11
"$RODFLOW" submit --db never.db --q 1 --dry-run > /dev/null
check "dry run creates no database" test ! -e never.db

# Refinement toward a target error of mu_c: new seeds, cold, where they help most.
"$RODFLOW" refine --db c.db --target-error-quasistatic 1e-4 --i-min 0.02 --i-max 0.3 \
  --max-seeds 3 --dry-run > refine_dry.out
check "refine dry run: plan printed" grep -q "Q = 1: error of mu_c .* predicted after: I = " refine_dry.out
check "refine dry run: nothing submitted" test "$(sql c.db "select count(*) from tasks")" = 11
"$RODFLOW" refine --db c.db --target-error-quasistatic 1e-4 --i-min 0.02 --i-max 0.3 \
  --max-seeds 3 > refine.out
n_new=$(sql c.db "select count(*) from tasks where state = 'queued'")
check "refine submits new seeds ($n_new)" test "$n_new" -gt 0
check "refine: new seeds only, cold starts" test \
  "$(sql c.db "select count(*) from tasks where state = 'queued' and (seed < 2 or parent_id is not null)")" = 0
check "refine: at most 3 seeds per point" test \
  "$(sql c.db "select max(c) from (select count(*) c from tasks group by q, inertial)")" -le 3
"$RODFLOW" refine --db c.db --target-error-quasistatic 1e-4 --i-min 0.02 --i-max 0.3 > refine2.out
check "refine waits for queued tasks" grep -q "still queued or running" refine2.out
"$RODFLOW" refine --db c.db --target-error-quasistatic 0 > refine_bad.out 2>&1
check "refine: bad target refused with exit 2 ($?)" grep -qF "'0' is not allowed: a finite number in (0, 1000000]" refine_bad.out
# The seeds refine added, run on a copy, except at Q = 1, I = 0.025 (left
# single-seed): aggregate calibrates the errors of each Q's points with fewer
# than 3 seeds by its seeds' spread at the points with 3, printing max(1,
# ratio) where above 1 with the dof and the points it scales; the same ratio
# and counts from the results by SQL.
cp c.db cal.db
"$RODFLOW" cancel --db cal.db --q 1 --inertial 0.025 --state queued > /dev/null
"$RODFLOW" worker --db cal.db --workdir wcal --until-empty --quiet &
"$RODFLOW" worker --db cal.db --workdir wcal --until-empty --quiet &
wait
"$RODFLOW" aggregate --db cal.db --i-min 0.02 --i-max 0.3 > cal.out 2>&1
check "calibration: aggregate on the seeds exits 0" test $? -eq 0
STEADY="coalesce(r.stop_reason, '') != 'max_strain_not_steady'"
for q in 1 1.5; do
  # ratio^2 = sum (n-1) sd^2 / rms^2 / sum (n-1) over the points with 3+ seeds.
  want=$(sql cal.db "select sqrt(sum((n - 1) * var / rms2) / sum(n - 1)), sum(n - 1)
    from (select count(*) n, (sum(r.mu * r.mu) - sum(r.mu) * sum(r.mu) / count(*)) / (count(*) - 1) var,
                 sum(r.mu_err * r.mu_err) / count(*) rms2
          from results r join tasks t on t.id = r.task_id where t.q = $q and $STEADY
          group by t.inertial having count(*) >= 3)")
  ratio=${want%|*} dof=${want#*|}
  few=$(sql cal.db "select count(*) from (select 1 from results r join tasks t on t.id = r.task_id
          where t.q = $q and $STEADY group by t.inertial having count(*) < 3)")
  check "calibration Q = $q: at least 4 dof from the seeds ($dof)" test "${dof:-0}" -ge 4
  shown=$(printf '%.2f' "$ratio")
  if [ "$few" -gt 0 ] && awk "BEGIN { exit !($ratio > 1 && \"$shown\" + 0 > 1) }"; then
    check "calibration Q = $q: mu x$shown ($dof dof, $few point(s)) printed, as from the results" \
      grep -q "^Q = $q: errors of points with fewer than 3 seeds .*[:,] mu x$shown ($dof dof, $few point(s))" cal.out
  else
    check "calibration Q = $q: no mu factor (ratio $ratio, $few point(s) with fewer seeds)" \
      bash -c "! grep -q '^Q = $q: .*[:,] mu x' cal.out"
  fi
done
check "calibration: Q = 1 keeps a point with fewer than 3 seeds" \
  test "$(sql cal.db "select count(*) from tasks where q = 1 and inertial = 0.025 and state = 'done'")" = 1
"$RODFLOW" cancel --db c.db --state queued > /dev/null

if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  "$RODFLOW" plot --db c.db --out figs --workdir w > plot.out 2>&1
  rc=$?
  check "plot exits 0 (got $rc)" test $rc -eq 0
  for f in rheology_vs_I quasistatic_vs_Q orientation dissipation_maps; do
    check "figure $f.png non-empty" test -s "figs/$f.png"
    check "figure $f.svg non-empty" test -s "figs/$f.svg"
  done
  check "no figure of the measures of friction for a frictionless campaign" \
    test ! -e figs/friction_vs_Q.png
else
  echo "SKIP: python3-matplotlib not installed, plot not tested"
fi

# The paper campaign's report and figures keep the maps where the HDF5 files
# are not (scripts/campaign_report.py --maps-data, scripts/plot_campaign.py).
if /usr/bin/python3 -c "import matplotlib, h5py" 2>/dev/null && [ -f "$SCRIPTS/campaign_report.py" ]; then
  REPORT=(/usr/bin/python3 "$SCRIPTS/campaign_report.py" --db c.db)
  row14() { grep '^| 14 | Dissipation' "$1" | cut -d'|' -f4; }
  # The rods' fresh packings whose averages began early: only an automatic
  # run of Q >= 1.5 from a fresh packing (no parent, or a chained one that
  # prepared its own) that found its steady state before strain 5 without
  # --strain-steady-min.
  early=$(/usr/bin/python3 -c "
import sys; sys.path.insert(0, '$SCRIPTS'); import campaign_report as c
base = dict(q=2.0, i=0.01, seed=1, parent=None, params={'target_error': 0.003},
            strain_steady=2.5, stop_reason='target_error')
rows = [base, dict(base, parent=5), dict(base, q=1.2), dict(base, strain_steady=6.0),
        dict(base, params={'target_error': 0.003, 'strain_steady_min': 5}), dict(base, params={}),
        dict(base, stop_reason='max_strain_not_steady'),
        dict(base, parent=5, seed=2, extra={'preparation_steps': 1000})]
print(c.early_fresh_rods(rows))")
  check "report: the early fresh packings of rods, a cold chained one included ($early)" \
    test "$early" = "[(2.0, 0.01, 1, 2.5), (2.0, 0.01, 2, 2.5)]"
  "${REPORT[@]}" --out rep1.md --workdir w --maps-data maps.json > /dev/null 2> rep1.err
  check "campaign report with the HDF5 files exits 0" test $? -eq 0
  check "maps data: one row per map (the 2 tasks of Q = 2)" test \
    "$(/usr/bin/python3 -c "import json; print(len(json.load(open('maps.json'))['maps']))")" = 2
  check "maps data: theta distributions kept" test \
    "$(/usr/bin/python3 -c "import json; print(sum('theta_pdf' in r for r in json.load(open('maps.json'))['maps']))")" = 2
  check "report: the maps' band/cap ratios" grep -q "Q = 2, I = 10^-1: " rep1.md
  check "maps data: each row's ring areas are its output.h5's dissipation/ring_area" \
    /usr/bin/python3 -c "
import json, h5py, sqlite3, sys
rows = json.load(open('maps.json'))['maps']
ids = dict(sqlite3.connect('c.db').execute('select params_hash, id from tasks'))
for r in rows:
    with h5py.File(f'w/task-{ids[r[\"params_hash\"]]}/output.h5', 'r') as f:
        if list(f['dissipation/ring_area'][:]) != r['ring_area'] or len(r['ring_area']) != 16: sys.exit(1)
"
  # A file from before dissipation/ring_area: its committed row gives the areas;
  # without a row it is named and left out, never weighted by a guess.
  cp -r w wold
  /usr/bin/python3 -c "
import glob, h5py
for p in glob.glob('wold/task-*/output.h5'):
    with h5py.File(p, 'r+') as f:
        if 'dissipation/ring_area' in f: del f['dissipation/ring_area']"
  cp maps.json maps_old.json
  "${REPORT[@]}" --out rep1o.md --workdir wold --maps-data maps_old.json > /dev/null 2> rep1o.err
  check "old files without ring areas: the committed rows' areas give the same maps" \
    test "$(row14 rep1.md)" = "$(row14 rep1o.md)"
  "${REPORT[@]}" --out rep1n.md --workdir wold > /dev/null 2> rep1n.err
  check "old files without ring areas and no data row: named and left out" \
    grep -q "maps left out because their output.h5 predates dissipation/ring_area" rep1n.md
  "${REPORT[@]}" --out rep2.md --workdir nowhere --maps-data maps.json > /dev/null 2> rep2.err
  check "report: the dissipation row is there" test -n "$(row14 rep1.md)"
  check "report without the HDF5 files: same maps from the data" test "$(row14 rep1.md)" = "$(row14 rep2.md)"
  "${REPORT[@]}" --out rep3.md --workdir nowhere > /dev/null 2> rep3.err
  check "report without files or data: says why" grep -q "the HDF5 files are not readable here" rep3.md
  # An empty map (a run stopped right after its map was restarted) is named and left out.
  cp -r w wempty
  tid=$(sql c.db "select id from tasks where q = 2 and inertial = 0.2")
  /usr/bin/python3 -c "import h5py; f = h5py.File('wempty/task-$tid/output.h5', 'r+'); f['dissipation/power_density'][...] = 0"
  "${REPORT[@]}" --out rep4.md --workdir wempty > /dev/null 2> rep4.err
  check "empty map named" grep -q "empty maps left out .*task $tid (Q = 2" rep4.md
  check "the map before it was emptied was used" grep -qF "Q = 2, I = 10^-0.7: " rep1.md
  check "empty map not used" bash -c "! grep -F 'Q = 2, I = 10^-0.7: ' rep4.md"
  # Figures: the theta distributions from the data; the maps (which need the
  # files' meshes) are not redrawn over the committed figure.
  mkdir -p figs2 && cp figs/dissipation_maps.png figs2/
  /usr/bin/python3 "$SCRIPTS/plot_campaign.py" --db c.db --out figs2 --workdir nowhere \
    --maps-data maps.json > plot2.out 2>&1
  check "plot from the data exits 0" test $? -eq 0
  check "orientation figure drawn from the data" test -s figs2/orientation.png
  check "ring-by-ring maps with the seeds' spread drawn from the data" test -s figs2/dissipation_rings.png
  check "theta distributions from the data" grep -q "theta distribution from the committed maps data" plot2.out
  check "maps not redrawn without their files" grep -q "are not here (their HDF5 files are on another machine)" plot2.out
  check "committed maps figure kept" cmp -s figs/dissipation_maps.png figs2/dissipation_maps.png
  # The data file keeps the rows of tasks whose files are not here, and a broken
  # one is refused, named, and left as it was.
  "${REPORT[@]}" --maps-only --workdir nowhere --maps-data maps.json
  check "maps-only without the files keeps the data" test \
    "$(/usr/bin/python3 -c "import json; print(len(json.load(open('maps.json'))['maps']))")" = 2
  head -c 100 maps.json > broken.json
  cp broken.json broken.orig
  "${REPORT[@]}" --out rep5.md --workdir w --maps-data broken.json > rep5.out 2>&1
  check "broken maps data refused with exit 1 ($?)" grep -q "broken.json is not a maps data file" rep5.out
  check "broken maps data left as it was" cmp -s broken.json broken.orig
  check "no report from broken maps data" test ! -e rep5.md
else
  echo "SKIP: python3-matplotlib or python3-h5py missing, campaign report not tested"
fi

echo "$pass passed, $fails failed"
test $fails -eq 0
