#!/usr/bin/env bash
# Integration test: a small real campaign -> rodflow report -> one
# self-contained HTML page, opened in headless Chromium (Debian's chromium):
# the figures decode, the results table has a row per done task with the
# database's values, the curves are aggregate's fits, the ETA is status's,
# text is escaped, nothing is loaded from outside; an empty campaign gives a
# page that says so; bad input fails naming the value and writes no page.
# Usage: report.sh path/to/rodflow [ARTIFACT_DIR]  (the page and a
# screenshot are kept there, default $TMPDIR/rodflow-report-artifacts)
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
ART="${2:-${TMPDIR:-/tmp}/rodflow-report-artifacts}"
CHROMIUM="$(command -v chromium || true)"
if [ -z "$CHROMIUM" ]; then
  echo "SKIP: chromium not installed (apt-get install chromium; scripts/setup.sh does)"
  exit 77
fi
TMP="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$TMP"' EXIT
cd "$TMP"
mkdir -p "$ART"

# Headless Chromium, its own profile; the load event has run when the DOM is dumped.
browse() {  # browse PAGE ACTION-OPTIONS...
  local page="$1"; shift
  timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --user-data-dir="$TMP/chromium" \
    --virtual-time-budget=10000 "$@" "file://$(realpath "$page")" 2> /dev/null
}
# The facts of a dumped DOM as JSON: the body's attributes, every table by id
# (header and rows of cell texts), the ETA, the images, the scripts and b
# elements, the error of each failed task.
cat > facts.py <<'EOF'
import html.parser, json, sys
class P(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.f = {"body": {}, "tables": {}, "count": {}, "img_alt": [], "ids": [], "text": {}}
        self.table = None; self.row = None; self.cell = None; self.cap = None
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.f["count"][tag] = self.f["count"].get(tag, 0) + 1
        if "id" in a: self.f["ids"].append(a["id"])
        if tag == "body": self.f["body"] = a
        if tag == "img": self.f["img_alt"].append(a.get("alt"))
        if tag == "table":
            self.table = self.f["tables"].setdefault(a.get("id"), {"header": [], "rows": []})
        if tag == "tr": self.row = []
        if tag in ("td", "th"): self.cell = ""
        if "id" in a and tag == "p": self.cap = a["id"]; self.f["text"][self.cap] = ""
    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.row is not None:
            self.row.append(self.cell); self.cell = None
        if tag == "tr" and self.table is not None:
            if self.row and all(c is not None for c in self.row):
                (self.table["rows"] if self.table["header"] else self.table["header"]).append(self.row)
            self.row = None
        if tag == "table": self.table = None
        if tag == "p": self.cap = None
    def handle_data(self, d):
        if self.cell is not None: self.cell += d
        if self.cap: self.f["text"][self.cap] += d
p = P(); p.feed(open(sys.argv[1]).read())
for t in p.f["tables"].values(): t["header"] = t["header"][0] if t["header"] else []
json.dump(p.f, sys.stdout)
EOF
facts() { /usr/bin/python3 facts.py "$1" > "$2"; }
# fact FACTS EXPRESSION: a Python expression over f (the facts), printed.
fact() { /usr/bin/python3 -c 'import json,sys; f=json.load(open(sys.argv[1])); t=f["tables"]; print(eval(sys.argv[2]))' "$@"; }

# The campaign: Q = 1 and 1.5 at three I each (a fixed-alpha fit each), run
# by two workers; then one task left queued, one failed and one "running"
# (set by hand: what a live campaign shows), with HTML in their texts.
SMALL=(--particles 120 --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02)
"$RODFLOW" submit --db c.db --q 1,1.5 --inertial 0.2,0.1,0.05 --seeds 1 "${SMALL[@]}" > /dev/null
"$RODFLOW" worker --db c.db --workdir w --until-empty --quiet &
"$RODFLOW" worker --db c.db --workdir w --until-empty --quiet &
wait
check "campaign done" test "$(sql c.db "select count(*) from tasks where state='done'")" = 6
"$RODFLOW" submit --db c.db --q 1 --inertial 0.4,0.3,0.025 --seeds 1 "${SMALL[@]}" > /dev/null
sql c.db "update tasks set state = 'failed', attempts = 3,
            last_error = 'blow-up <script>alert(1)</script> & \"x\" < y' || char(10) || 'line 2'
          where inertial = 0.4;
          update tasks set state = 'running', lease_owner = 'vm:<b>7</b>', lease_token = 't',
            lease_expiry = 1e12, heartbeat = strftime('%s', 'now'), progress = 0.25,
            progress_text = 'shear <i>25 %</i>' where inertial = 0.3"
WINDOW=(--i-min 0.02 --i-max 0.3)
start=$(date +%s%N)
"$RODFLOW" report --db c.db --out report.html --workdir w "${WINDOW[@]}" > report.out 2> report.err
rc=$?
echo "report took $((($(date +%s%N) - start) / 1000000)) ms"
check "report exits 0 (got $rc)" test $rc -eq 0
check "report says where the page is" grep -q "^wrote report.html: 6 done task(s)" report.out
check "the campaign's curves table untouched" test "$(sql c.db "select count(*) from curves")" = 0
check "no temporary file left beside the page" test -z "$(ls -A | grep '\.tmp-')"
check "self-contained: every src a data: URI, no link, no http" \
  test -z "$(grep -o 'src="[^"]*\|<link\|https\?://' report.html | grep -v '^src="data:image/png;base64,')"

browse report.html --dump-dom > dom.html
facts dom.html f.json
figures=$(fact f.json 'f["body"].get("data-figures")')
loaded=$(fact f.json 'f["body"].get("data-figures-loaded")')
echo "figures: $loaded of $figures decoded"
check "figures on the page (data-figures = $figures)" test "$figures" -gt 0
check "every figure decoded ($loaded of $figures)" test "$loaded" = "$figures"
# The same figures as `rodflow plot` makes from aggregate's fits (on a copy).
cp c.db agg.db
"$RODFLOW" aggregate --db agg.db "${WINDOW[@]}" > agg.out
"$RODFLOW" plot --db agg.db --out figs --workdir w > /dev/null
check "one figure per PNG of plot" test "$figures" = "$(ls figs/*.png | wc -l)"
check "figures named as plot's" test "$(fact f.json '" ".join(sorted(f["img_alt"]))')" = \
  "$(cd figs && ls *.png | sed 's/\.png$//' | sort | tr '\n' ' ' | sed 's/ $//')"
# A browser takes a truncated PNG's size from its header: the bytes are
# compared too, each data: URI decoded against plot's file of that name.
check "each figure byte for byte plot's PNG" /usr/bin/python3 -c '
import base64, re, sys
imgs = re.findall(r"<img alt=\"([^\"]*)\" src=\"data:image/png;base64,([^\"]*)\"", open("report.html").read())
sys.exit(not imgs or any(base64.b64decode(b, validate=True) != open("figs/%s.png" % a, "rb").read()
                         for a, b in imgs))'

# What a reader came for first: the fits, then one row per point, the tasks last.
check "order: curves, points, every task, task counts" test \
  "$(fact f.json '[i for i in f["ids"] if i in ("curves", "points", "results", "task-counts")]')" = \
  "['curves', 'points', 'results', 'task-counts']"
check "points: one row per (Q, I)" test "$(fact f.json 'len(t["points"]["rows"])')" = \
  "$(sql c.db "select count(*) from results_by_point")"
check "points: the seeds' mean of mu (one seed: the run's value)" test \
  "$(fact f.json 't["points"]["rows"][0][3].split(" ")[0]')" = \
  "$(sql c.db "select printf('%.4g', mu) from results_by_point order by q, inertial limit 1")"

# Results: one row per done task, in id order, with the database's values.
check "results: one row per done task" test "$(fact f.json 'len(t["results"]["rows"])')" = \
  "$(sql c.db "select count(*) from tasks where state = 'done'")"
check "results: the done tasks' ids" test "$(fact f.json '",".join(r[0] for r in t["results"]["rows"])')" = \
  "$(sql c.db "select group_concat(id) from (select id from tasks where state = 'done' order by id)")"
mu_db=$(/usr/bin/python3 -c 'import sys; print("%.4g +- %.2g" % tuple(map(float, sys.argv[1].split("|"))))' \
  "$(sql c.db "select mu, mu_err from results where task_id = 4")")
check "results: mu of task 4 as in the database ($mu_db)" test \
  "$(fact f.json 't["results"]["rows"][3][t["results"]["header"].index("mu")].replace("\u00b1", "+-")')" = "$mu_db"
check "run details: stop reason of each task" test \
  "$(fact f.json 'len([r for r in t["run-details"]["rows"] if "fixed_strain" in r])')" = 6

# Curves: aggregate's fits over the same window.
check "curves table: one row per fit of aggregate" test "$(fact f.json 'len(t["curves"]["rows"])')" = \
  "$(sql agg.db "select count(*) from curves where fit = 'fixed'")"
mu_c=$(/usr/bin/python3 -c 'import sys; print("%.5g +- %.2g" % tuple(map(float, sys.argv[1].split("|"))))' \
  "$(sql agg.db "select value, error from curves where q = 1.5 and quantity = 'mu' and fit = 'fixed'")")
check "curves: mu_c of Q = 1.5 as aggregate's ($mu_c)" test \
  "$(fact f.json '[r[2] for r in t["curves"]["rows"] if r[:2] == ["1.5", "mu"]][0].replace("\u00b1", "+-")')" = "$mu_c"
"$RODFLOW" report --db c.db --out default.html > default.out 2> /dev/null
check "default window as aggregate's: no I in [10^-3.5, 0.01], no fit" \
  grep -q "wrote default.html: 6 done task(s), 0 curve fit(s)" default.out

# Tasks and ETA: status's counts, its remaining-work sentence word for word.
check "task counts" test "$(fact f.json '" ".join(t["task-counts"]["rows"][0])')" = "1 1 6 1 0 9"
"$RODFLOW" status --db c.db > status.out
check "ETA as status prints it" test "$(fact f.json 'f["text"]["eta"]')" = "$(grep '^remaining:' status.out)"
check "ETA at the running task" grep -q "ETA .* at 1 running task(s)" status.out
check "running task listed" test "$(fact f.json 't["running"]["rows"][0][4]')" = "vm:<b>7</b>"
# Escaping: the texts come back as they are, and make no element.
check "failed task's error shown as text" test \
  "$(fact f.json 't["failed"]["rows"][0][5]')" = "$(sql c.db "select last_error from tasks where state = 'failed'")"
check "escaped: the page's one script only" test "$(fact f.json 'f["count"].get("script")')" = 1
check "escaped: no b or i element" test "$(fact f.json 'f["count"].get("b", 0) + f["count"].get("i", 0)')" = 0

browse report.html --window-size=1400,3000 --screenshot="$ART/report.png" > /dev/null
cp report.html "$ART/report.html"
check "screenshot taken" test -s "$ART/report.png"
echo "artifacts: $ART/report.html, screenshot $ART/report.png"

# An empty campaign (nothing finished): a page that says so, no figures.
"$RODFLOW" submit --db empty.db --q 1 --inertial 0.1 "${SMALL[@]}" > /dev/null
"$RODFLOW" report --db empty.db --out empty.html > empty.out 2>&1
check "empty campaign: exit 0" grep -q "wrote empty.html: 0 done task(s)" empty.out
browse empty.html --dump-dom > empty_dom.html
facts empty_dom.html e.json
check "empty campaign: says so" test "$(fact e.json '"no-results" in f["ids"]')" = True
check "empty campaign: no results table" test "$(fact e.json '"results" in t')" = False
check "empty campaign: zero figures, load event ran" test \
  "$(fact e.json 'f["body"].get("data-figures"), f["body"].get("data-figures-loaded")')" = "('0', '0')"
check "empty campaign: the queued task counted" test "$(fact e.json 't["task-counts"]["rows"][0][0]')" = 1

# Bad input: exit non-zero, the value named, no page written.
bad() {  # bad NAME EXPECTED-TEXT OUT ARGS...
  local name="$1" text="$2" out="$3"; shift 3
  "$RODFLOW" report "$@" > bad.out 2>&1
  local rc=$?
  check "$name: exit non-zero (got $rc)" test $rc -ne 0
  check "$name: message names it" grep -qF -- "$text" bad.out
  check "$name: no page" test ! -e "$out"
}
bad "missing database" "missing.db" x1.html --db missing.db --out x1.html
check "missing database not created" test ! -e missing.db
bad "--out in a missing folder" "folder 'nowhere/deeper' does not exist" nowhere/deeper/x.html \
  --db c.db --out nowhere/deeper/x.html
mkdir adir
bad "--out a folder" "--out 'adir' is a folder" adir/index.html --db c.db --out adir
bad "empty --out" "--out" "" --db c.db --out ""
bad "bad fit window" "I range [0.500000, 0.100000]" x2.html --db c.db --out x2.html --i-min 0.5 --i-max 0.1
bad "missing workdir" "--workdir 'nowork'" x3.html --db c.db --out x3.html --workdir nowork
echo "not a database" > text.db
bad "not a database" "--db text.db: cannot read it as an SQLite database" x4.html --db text.db --out x4.html
# A failure after the snapshot (no plot script): the old page stays as it was.
echo "old page" > keep.html
RODFLOW_SCRIPTS="$TMP/noscripts" "$RODFLOW" report --db c.db --out keep.html --force > late.out 2>&1
rc=$?
check "late failure: exit non-zero (got $rc)" test $rc -ne 0
check "late failure: says why" grep -q "plot script .*noscripts/plot_campaign.py not found" late.out
check "late failure: the old page untouched" test "$(cat keep.html)" = "old page"
check "late failure: no temporary file left" test -z "$(ls -A | grep '\.tmp-')"

echo "$pass passed, $fails failed"
test $fails -eq 0
