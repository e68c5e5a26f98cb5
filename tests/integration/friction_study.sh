#!/usr/bin/env bash
# Friction downstream (issue 29, item 6): submit sweeps mu_p like Q, results
# and aggregate are per (Q, mu_p), the curves table and views carry the
# friction, export and import keep it (task hashes), plot and report show it;
# a frictionless campaign's tasks keep their hashes. The measures of friction
# (sliding fraction, mobilisation) are fitted, reported and drawn for
# mu_p > 0 only.
# Usage: friction_study.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
R="$(realpath "$1")"
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
SMALL=(--particles 150 --strain-equilibrate 0.3 --strain-average 0.3 --sample-strain 0.01)

"$R" submit --db f.db --q 1 --friction 0,0.5 --inertial 0.1,0.07,0.05 "${SMALL[@]}" > sub.out 2>&1
check "submit --friction 0,0.5: 6 tasks" test "$(sql f.db "select count(*) from tasks")" = 6
check "... the frictional ones say mu_p" test "$(grep -c 'mu_p = 0.5' sub.out)" = 3
check "... friction in their parameters only when > 0" \
  test "$(sql f.db "select count(*) from tasks where params_json like '%friction%'")" = 3
"$R" submit --db plain.db --q 1 --inertial 0.1,0.07,0.05 "${SMALL[@]}" > /dev/null 2>&1
check "the frictionless tasks' hashes are those of a submit without --friction" \
  test "$(sql f.db "select group_concat(params_hash) from (select params_hash from tasks where params_json not like '%friction%' order by params_hash)")" = \
       "$(sql plain.db "select group_concat(params_hash) from (select params_hash from tasks order by params_hash)")"
"$R" worker --db f.db --workdir w --until-empty --quiet
check "all done" test "$(sql f.db "select count(*) from tasks where state = 'done'")" = 6
fric_id="$(sql f.db "select id from tasks where params_json like '%friction%' limit 1")"
plain_id="$(sql f.db "select id from tasks where params_json not like '%friction%' limit 1")"
check "a frictional output.h5 has the angular velocities (N x 3)" \
  bash -c 'h5dump -H -d final/angular_velocities "$1" | grep -q "SIMPLE { ( [0-9]*, 3 )"' _ "w/task-$fric_id/output.h5"
check "a frictionless one has none (its datasets as before)" \
  bash -c '! h5dump -H -d final/angular_velocities "$1" > /dev/null 2>&1' _ "w/task-$plain_id/output.h5"
check "results_by_point: a point per (Q, mu_p, I)" \
  test "$(sql f.db "select count(*) from results_by_point")" = 6
check "results_full names the friction" \
  test "$(sql f.db "select count(*) from results_full where friction = 0.5")" = 3
"$R" results --db f.db > res.out
check "results shows a mu_p column" grep -q "mu_p" res.out
"$R" fit-window --db f.db --i-min 0.04 --i-max 0.2 > /dev/null
"$R" aggregate --db f.db > agg.out 2>&1
check "aggregate exits 0" test $? -eq 0
check "... a table per mu_p" test "$(grep -c '^friction mu_p = ' agg.out)" = 2
check "curves per (Q, mu_p)" \
  test "$(sql f.db "select count(distinct friction) from curves_fixed where quantity = 'mu'")" = 2
for qty in sliding_fraction mobilisation; do
  check "curves: $qty fitted for mu_p = 0.5 only (alpha as mu's)" \
    test "$(sql f.db "select group_concat(friction || ' ' || alpha) from curves_fixed where quantity = '$qty'")" = "0.5 0.4"
  check "... no message about it for mu_p = 0" \
    bash -c "! sed -n '/^friction mu_p = 0:/,/^friction mu_p = 0.5:/p' agg.out | grep -q '$qty'"
  check "... in aggregate's mu_p = 0.5 table" \
    bash -c "sed -n '/^friction mu_p = 0.5:/,\$p' agg.out | grep -q '^1 *$qty *[0-9]'"
done
# Physics: a fraction and a ratio to the Coulomb limit; a sliding contact is
# fully mobilised (|F_t| = mu_p F_n), so per run mobilisation >= sliding_fraction.
f_c=$(sql f.db "select value from curves_fixed where quantity = 'sliding_fraction'")
m_c=$(sql f.db "select value from curves_fixed where quantity = 'mobilisation'")
check "0 <= sliding_fraction_c $f_c <= 1, 0 <= mobilisation_c $m_c <= 1" \
  /usr/bin/python3 -c "import sys; sys.exit(0 if 0 <= $f_c <= 1 and 0 <= $m_c <= 1 else 1)"
check "every frictional run: 0 < sliding_fraction <= mobilisation < 1" \
  test "$(sql f.db "select count(*) from results_full where friction = 0.5 and sliding_fraction > 0 and mobilisation >= sliding_fraction - 1e-9 and mobilisation < 1")" = 3
# Friction raises mu at every I (point by point: the I -> 0 fit of three
# runs of 150 grains over strain 0.3 has an error larger than the effect).
raised=$(sql f.db "select count(*) from results_full a join results_full b
  on a.inertial = b.inertial and a.friction = 0.5 and b.friction = 0 where a.mu > b.mu + 0.05")
check "friction raises mu at each of the 3 I by more than 0.05" test "$raised" = 3
"$R" export-results --db f.db --out f.csv > /dev/null
"$R" import-results --db again.db f.csv > /dev/null 2>&1
check "export and import keep friction (hashes checked on import)" \
  test "$(sql again.db "select count(*) from results_full where friction = 0.5")" = 3
"$R" report --db f.db --out r.html > /dev/null 2>&1
check "the report's curves have a mu_p column" grep -q "<th>mu_p</th>" r.html
check "... and the measures of friction's rows" \
  test "$(grep -o '<td>0.5</td><td>\(sliding_fraction\|mobilisation\)</td>' r.html | wc -l)" = 2
check "... none for mu_p = 0" \
  bash -c "! grep -q '<td>0</td><td>\(sliding_fraction\|mobilisation\)</td>' r.html"
check "... and their table, one row per (mu_p > 0, Q), a value in each cell" \
  /usr/bin/python3 -c '
import re, sys
t = re.search(r"<table id=\"friction-curves\">(.*?)</table>", open("r.html").read(), re.S).group(1)
rows = re.findall(r"<tr>(.*?)</tr>", t.split("<tbody>")[1], re.S)
cells = [re.findall(r"<td>(.*?)</td>", r) for r in rows]
sys.exit(0 if len(cells) == 1 and cells[0][:2] == ["0.5", "1"] and len(cells[0]) == 4
         and all("\u00b1" in c for c in cells[0][2:]) else 1)'
check "... its figure on the page" grep -q 'alt="friction_vs_Q"' r.html
"$R" plot --db f.db --out figs > plot.out 2>&1
check "plot draws the frictional campaign" test -s figs/quasistatic_vs_Q.png
check "plot draws the quasi-static measures of friction" test -s figs/friction_vs_Q.png
# The study's Markdown page (scripts/friction_report.py, docs/friction.md).
/usr/bin/python3 "$SRC/scripts/friction_report.py" --db f.db --out fr.md > /dev/null 2>&1
frrc=$?
check "friction_report.py --db: exit 0" test "$frrc" -eq 0
check "friction_report.py: a row of values per (mu_p, Q)" \
  test "$(grep -c '^| \(0\|0.5\) | 1 | 3 | [0-9-]' fr.md)" = 2
check "... the measures of friction for mu_p = 0.5 only" \
  awk -F'|' '/^\| 0\.5 \| 1 \| 3 \| [0-9-]/ { n5++; if (!($10 ~ /±/ && $11 ~ /±/)) bad++ }
             /^\| 0 \| 1 \| 3 \| [0-9-]/ { n0++; if (!($10 ~ /—/ && $11 ~ /—/)) bad++ }
             END { exit !(n5 == 1 && n0 == 1 && bad == 0) }' fr.md
check "... one Q: too few Q for the shape, per mu_p" \
  test "$(grep -c '| too few Q (1 of 3) |' fr.md)" = 2
# A frictional campaign file through scripts/campaign_data.sh: run, then report
# (the friction page, from the exported data and a frictionless reference).
mkdir -p ct/c ct/d
cp -r "$SRC/scripts" ct/
printf '%s\n' 'name = "fc"' 'data = "../d/fc.csv"' '[defaults]' 'particles = 150' \
  'strain-equilibrate = 0.3' 'strain-average = 0.3' 'friction = [0.5]' '[fit]' 'i-min = 0.04' \
  'i-max = 0.2' '[[pass]]' 'name = "p"' '[[pass.block]]' 'q = [1]' \
  'inertial = [0.1, 0.07, 0.05]' > ct/c/fc.toml
"$R" worker --db plain.db --workdir wp --until-empty --quiet  # the frictionless reference
"$R" export-results --db plain.db --out ct/d/plain.csv > /dev/null 2>&1
(cd ct && OUT=out RODFLOW="$R" scripts/campaign_data.sh run c/fc.toml) > ct.out 2>&1
check "campaign_data.sh run: a frictional file's 3 tasks exported" \
  test "$(($(wc -l < ct/d/fc.csv) - 1))" = 3
(cd ct && OUT=out RODFLOW="$R" scripts/campaign_data.sh report c/fc.toml \
   --reference d/plain.csv --markdown d/fc.md --figures d/figs) > ctr.out 2>&1
ctrc=$?
check "campaign_data.sh report: exit 0" test "$ctrc" -eq 0
check "... the frictionless reference beside it" grep -q '^| 0 | 1 | 3 | [0-9-]' ct/d/fc.md
check "... the friction page, not the paper's statements" \
  bash -c "grep -q '^# The friction study' ct/d/fc.md && ! grep -q 'statement by statement' ct/d/fc.md"
check "... mu_p = 0.5 fitted, its measures of friction given" \
  grep -q '^| 0.5 | 1 | 3 | [0-9-].*±.*±' ct/d/fc.md
check "... the figures drawn" test -s ct/d/figs/friction_vs_Q.png
check "... the page's figure (mu_c per mu_p with the reference), PNG and SVG" \
  bash -c "/usr/bin/python3 -c 'import sys; sys.exit(open(sys.argv[1], \"rb\").read(8) != b\"\\x89PNG\\r\\n\\x1a\\n\")' ct/d/figs/friction_curves.png && grep -q '<svg' ct/d/figs/friction_curves.svg"
check "... linked from the page, relative to it" \
  grep -q '^!\[mu_c, mu_c - mu_c(1), phi_c and Z_c against Q per mu_p\](figs/friction_curves.png)$' ct/d/fc.md
check "... and plot_campaign.py's figures beside it" \
  grep -q '^Beside it.*\[friction_vs_Q\](figs/friction_vs_Q.png)' ct/d/fc.md
/usr/bin/python3 "$SRC/scripts/friction_report.py" --db f.db --figure fig.jpg > fj.out 2>&1
fjrc=$?
check "friction_report.py: a --figure not ending in .png refused (exit 2), naming it" \
  bash -c "test $fjrc -eq 2 && grep -q \"figure 'fig.jpg' must end in .png\" fj.out && test ! -e fig.jpg"
(cd ct && OUT=out RODFLOW="$R" scripts/campaign_data.sh report c/fc.toml \
   --reference d/none.csv) > ctn.out 2>&1
ctnrc=$?
check "campaign_data.sh report: a missing --reference refused (exit 2), naming it" \
  bash -c "test $ctnrc -eq 2 && grep -q \"none.csv' does not exist\" ctn.out"
echo "$pass passed, $fails failed"
test $fails -eq 0
