#!/usr/bin/env bash
# The falls of a newcomer's first hour, each refused or explained (issue
# "a newcomer's first hour", items 2-6): one spelling per key, TOML lists,
# config errors naming file and key, did-you-mean, --seed on submit,
# databases created only by submit and import-results, --input/--out with
# --force and never over the input, a fit window with no point, the
# campaign's stored window, requested and measured I, unconverged errors.
# Usage: newcomer.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
R="$(realpath "$1")"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
TINY=(--particles 60 --strain-equilibrate 0.1 --strain-average 0.2 --sample-strain 0.02)

# --- 2. One spelling per key.
printf 'strain_equilibrate = 0.1\nparticles = 60\nstrain-average = 0.2\nsample-strain = 0.02\n' > under.toml
"$R" run --config under.toml --quiet > under.out 2> under.err
check "TOML key with underscores is read (exit $?)" grep -q "mu" under.out
check "... with a note naming the dashed key" grep -q "key 'strain_equilibrate' of config file 'under.toml' read as 'strain-equilibrate'" under.err
"$R" run "${TINY[@]}" --strain_average 0.2 --quiet > /dev/null 2> opt.err
check "--strain_average is read as --strain-average, with a note" grep -q "'--strain_average' read as '--strain-average'" opt.err
printf 'q = 1.5\nseeds = [1, 2]\ninertial = [0.1, 0.05]\n' > list.toml
"$R" submit --db list.db --config list.toml "${TINY[@]}" --particles 200 > list.out 2>&1
check "a TOML array for seeds works" test "$(sql list.db "select count(*) from tasks")" = 4
check "... seeds 1 and 2" test "$(sql list.db "select group_concat(distinct seed) from tasks")" = "1,2"
printf 'particles = [1, 2]\n' > scalar.toml
"$R" run --config scalar.toml > /dev/null 2> scalar.err
check "an array for a one-value key is refused (exit 2)" test $? -eq 2
check "... naming the key and the file" grep -q "key 'particles' in config file 'scalar.toml' is a list" scalar.err
printf 'particles = 1\n' > bad.toml
"$R" run --config bad.toml > /dev/null 2> bad.err
check "a bad config value: exit 2" test $? -eq 2
check "... names the file, the key and what is allowed" \
  bash -c "grep -q \"key 'particles' of config file 'bad.toml'\" bad.err && grep -q 'an integer in \[2' bad.err"
printf 'dry-run = true\n' > nonrun.toml
"$R" submit --db x.db --config nonrun.toml > /dev/null 2> nonrun.err
check "dry-run is not a config key" grep -q "key 'dry-run' in config file 'nonrun.toml' is not a run parameter" nonrun.err
check "... and the allowed keys are run parameters only" \
  bash -c "grep -q 'allowed keys: ' nonrun.err && ! grep -qE 'allowed keys:.*(, db|dry-run,|, json|, threads)' nonrun.err"
printf 'dissipation-map = true\nq = 2\n' > flag.toml
"$R" submit --db flag.db --config flag.toml --dry-run > flag.out 2>&1
check "a switch in TOML (dissipation-map = true) is accepted" grep -q "task(s) to run" flag.out
check "the --seed help names what the seed draws" bash -c "'$R' run --help | grep -q 'radii, positions and orientations'"

# --- 4. Typos, --seed, databases.
"$R" run --partciles 200 > /dev/null 2> typo.err
check "a typo: exit 2" test $? -eq 2
check "... with the nearest option" grep -q "unknown option '--partciles'; did you mean '--particles'?" typo.err
"$R" submit --db seed.db --seed 7 "${TINY[@]}" > /dev/null 2> seed.err
check "submit --seed N is one seed" test "$(sql seed.db "select group_concat(seed) from tasks")" = 7
check "submit says it created the database" grep -q "created the database 'seed.db'" seed.err
"$R" submit --db seed.db --seed 8 "${TINY[@]}" > /dev/null 2> seed2.err
check "... and says nothing when it existed" bash -c "! grep -q 'created' seed2.err"
for cmd in status results worker aggregate report plot export-results refine fit-window; do
  extra=()
  case $cmd in
    worker) extra=(--workdir w) ;;
    report) extra=(--out r.html) ;;
    plot) extra=(--out f) ;;
    export-results) extra=(--out e.csv) ;;
    refine) extra=(--target-error-quasistatic 0.01) ;;
  esac
  "$R" $cmd --db stduy.db "${extra[@]}" > /dev/null 2> miss.err
  rc=$?
  check "$cmd refuses a missing database (exit $rc)" test $rc -eq 2
  check "... naming it" grep -q "the database 'stduy.db' does not exist" miss.err
  check "... and creates nothing" test ! -e stduy.db
done

# --- 3. --input / --out, --force, never over the input.
"$R" run "${TINY[@]}" --snapshot-strain 0.1 --quiet --out snap.h5 > /dev/null
cp snap.h5 snap.keep
"$R" export-snapshot --output snap.h5 --format lammps --out snap.h5 > /dev/null 2> over.err
check "export over its own input is refused (exit $?)" grep -q "is the command's input" over.err
check "... the input intact" cmp -s snap.h5 snap.keep
check "... the older --output is read as --input with a note" grep -q "'--output' is the older name of '--input'" over.err
"$R" export-snapshot --input snap.h5 --format lammps --out snap.dump > /dev/null
echo "keep me" > keep.txt
cp keep.txt snap.dump
"$R" export-snapshot --input snap.h5 --format lammps --out snap.dump > /dev/null 2> exists.err
check "an existing output is refused without --force" grep -q "'snap.dump' exists: give --force" exists.err
check "... and left as it was" cmp -s snap.dump keep.txt
"$R" export-snapshot --input snap.h5 --format lammps --out snap.dump --force > /dev/null
check "--force overwrites it" grep -q "ITEM: TIMESTEP" snap.dump
"$R" run "${TINY[@]}" --quiet --out snap.h5 > /dev/null 2> runover.err
check "run --out refuses an existing file" grep -q "'snap.h5' exists" runover.err
cp under.toml under.keep
"$R" run --config under.toml --quiet --out under.toml --force > /dev/null 2> cfgover.err
check "run --out over its config file is refused, even with --force" grep -q "is the command's input" cfgover.err
check "... the config file intact" cmp -s under.toml under.keep
"$R" export-results --db seed.db --out seed.db > /dev/null 2> dbover.err
check "export-results over its database is refused" grep -q "is the command's input" dbover.err
check "... the database intact" test "$(sql seed.db "select count(*) from tasks")" = 2

# --- 5, 6. Fit windows; requested and measured I; unconverged errors.
"$R" submit --db fit.db --q 1 --inertial 0.1,0.07,0.05 "${TINY[@]}" > /dev/null 2>&1
"$R" worker --db fit.db --workdir fw --until-empty --quiet > /dev/null 2>&1
"$R" aggregate --db fit.db > agg.out 2> agg.err
check "a window with no point: exit 2" test $? -eq 2
check "... naming the window and the I of the data" \
  grep -q "no result lies in the fit window I in \[0.0003162, 0.01\]: the data have I = 0.05, 0.07, 0.1" agg.err
"$R" fit-window --db fit.db --i-min 0.04 --i-max 0.2 > fw.out
check "fit-window stores the window" grep -q "is now I in \[0.04, 0.2\]" fw.out
"$R" aggregate --db fit.db > agg2.out 2>&1
check "aggregate uses the stored window" grep -q "fit window: I in \[0.04, 0.2\]" agg2.out
check "... and fits" test "$(sql fit.db "select count(*) from curves where fit = 'fixed' and quantity = 'mu'")" = 1
"$R" aggregate --db fit.db --i-min 0.06 > agg3.out 2>&1
check "an option overrides the stored window for one call" grep -q "fit window: I in \[0.06, 0.2\]" agg3.out
"$R" fit-window --db fit.db > fw2.out
check "... which stays as it was" grep -q "I in \[0.04, 0.2\]" fw2.out
"$R" report --db fit.db --out fit.html > /dev/null 2>&1
check "report uses the stored window" grep -q "over I in \[0.04, 0.2\]" fit.html
"$R" run "${TINY[@]}" --inertial 0.1 --json --quiet > j.json
check "run --json: the requested I is inertial" grep -qE '"inertial": ?0.1(0000000000000001)?,' j.json
check "... the measured one inertial_measured" grep -q '"inertial_measured":' j.json
check "... each once" test "$(grep -o '"inertial":' j.json | wc -l)" = 1
check "errors_not_converged is stored per result" \
  test "$(sql fit.db "select count(*) from results where errors_not_converged is not null")" = 3
"$R" results --db fit.db > res.out
if [ "$(sql fit.db "select count(*) from results where errors_not_converged != 'none'")" -gt 0 ]; then
  check "results marks an unconverged error with *" grep -q "error not converged" res.out
fi
"$R" results --db fit.db --format csv > res.csv
check "results csv carries errors_not_converged" grep -q "errors_not_converged" res.csv

echo "$pass passed, $fails failed"
test $fails -eq 0
