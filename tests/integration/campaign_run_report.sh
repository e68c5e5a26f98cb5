#!/usr/bin/env bash
# `rodflow campaign run`'s --stop-on-failure and --after-task, and the head
# of `campaign report`'s page (issue 30):
# - a study whose first task fails (an overlap limit no step meets): with
#   --stop-on-failure the run ends (exit 1) after that task, the rest left
#   queued, the data exported and the --after-task command run once, with
#   the RODFLOW_* variables, after the export; without it the rest runs, a
#   failing --after-task is reported and the run goes on;
# - --after-task and --stop-on-failure refused with --slurm (exit 2);
# - config/campaigns/nagy2017.toml's page (the committed data imported)
#   states the file's name, its axes and protocol at the top, with the
#   values that scripts/campaign_file.py (a reader of its own) finds in the
#   file; in headless Chromium (Debian's chromium; those checks skipped
#   without it) the block is within the page's width, and a page of
#   `rodflow report` (no campaign file) has no such block.
# Usage: campaign_run_report.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
R="$(realpath "$1")"
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
TMP="$(mktemp -d)"
trap '[ -n "${KEEP:-}" ] || rm -rf "$TMP"' EXIT
cd "$TMP" || exit 1

# --- stop at the first failure, a command after each task -------------------
cat > fail.toml << 'EOF'
name = "fail"
data = "fail-data.csv"
[defaults]
particles = 100
strain-equilibrate = 0.05
strain-average = 0.05
sample-strain = 0.01
[[pass]]
name = "p"
[[pass.block]]
q = [1]
log10-inertial = [-1, -1.5]
overlap-limit = 0.0000001
[[pass.block]]
q = [1.5]
log10-inertial = [-1]
EOF
HOOK='echo "$RODFLOW_CAMPAIGN|$RODFLOW_DB|$RODFLOW_WORKDIR|$RODFLOW_DATA|$RODFLOW_DONE|$RODFLOW_FAILED|$(($(wc -l < "$RODFLOW_DATA") - 1))" >> hook.txt'
"$R" campaign run fail.toml --db f.db --stop-on-failure --after-task "$HOOK" > run1 2>&1
rc=$?
check "stop-on-failure: exit 1 (got $rc)" test $rc -eq 1
check "stop-on-failure: says why it stopped" grep -q "1 task(s) failed (--stop-on-failure)" run1
check "stop-on-failure: one task failed, the other two left queued" \
  test "$(sql f.db "select group_concat(state, ',') from (select state from tasks order by id)")" = \
  "failed,queued,queued"
check "stop-on-failure: the data exported" test -f fail-data.csv
check "after-task: run once, after the task" test "$(wc -l < hook.txt)" = 1
check "after-task: RODFLOW_CAMPAIGN, _DB, _WORKDIR, _DATA, _DONE, _FAILED; the data written before" \
  test "$(cat hook.txt)" = "fail.toml|f.db|f-work|fail-data.csv|0|1|0"

"$R" campaign run fail.toml --db f.db --after-task "$HOOK; exit 3" > run2 2>&1
rc=$?
check "without stop-on-failure: the rest runs (exit 1: a task failed)" test $rc -eq 1
check "without stop-on-failure: 2 failed, 1 done" \
  test "$(sql f.db "select group_concat(state, ',') from (select state from tasks order by id)")" = \
  "failed,failed,done"
check "after-task: run after each of the 2 tasks" test "$(wc -l < hook.txt)" = 3
check "after-task: the last call saw the done task in the data" \
  test "$(tail -1 hook.txt | cut -d'|' -f5,7)" = "1|1"
check "after-task: a failing command reported, the run went on" \
  grep -q "after-task .* exited with 3; the run goes on" run2

for opt in "--after-task true" --stop-on-failure; do
  # shellcheck disable=SC2086
  "$R" campaign run fail.toml --db s.db --slurm --slurm-dir "$TMP/slurm" $opt > /dev/null 2>&1
  check "refused with --slurm: $opt (exit 2)" test $? -eq 2
done

# --- the campaign file at the top of its report page ------------------------
NAGY="$SRC/config/campaigns/nagy2017.toml"
"$R" campaign import "$NAGY" --db paper.db > /dev/null
"$R" campaign report "$NAGY" --db paper.db --out paper.html > report.out 2>&1
check "report: exits 0" test $? -eq 0
# The block's rows as label<TAB>text, and the values an independent reader finds.
/usr/bin/python3 - paper.html > block.txt << 'EOF'
import html.parser, sys
class P(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(); self.inside = False; self.cells = None; self.rows = []
    def handle_starttag(self, tag, attrs):
        if tag == "table" and ("id", "campaign") in attrs: self.inside = True
        if self.inside and tag == "tr": self.cells = []
        if self.inside and tag == "td": self.cells.append("")
    def handle_endtag(self, tag):
        if tag == "table": self.inside = False
        if self.inside and tag == "tr": self.rows.append(self.cells); self.cells = None
    def handle_data(self, d):
        if self.inside and self.cells: self.cells[-1] += d
p = P(); p.feed(open(sys.argv[1]).read())
for r in p.rows: print("\t".join(r))
EOF
row() { awk -F'\t' -v l="$1" '$1 == l {print $2}' block.txt; }
expect=$(cd "$SRC/scripts" && /usr/bin/python3 -c '
import sys
from campaign_file import Campaign
c = Campaign(sys.argv[1])
g = "%g"
print("Q = " + ", ".join(g % q for q in sorted({q for q, _ in c.grid()})))
print("I = " + ", ".join("10^" + g % li for li in c.log10_is()))
print("seeds " + ", ".join(str(s) for s in sorted({s for _, _, s in c.tasks(optional=True)})))
print("N = " + ", ".join(str(n) for n in c.particles()))
print("target-error " + ", ".join(g % t for t in c.target_errors()))
print("%d tasks in all" % len(c.tasks(optional=True)))
print(c.repair["stop-reason"])' "$NAGY")
check "report: the block is at the top, before the figures" \
  /usr/bin/python3 -c 'import sys; s = open(sys.argv[1]).read(); sys.exit(not 0 < s.find("id=\"campaign\"") < s.find("<h2>Figures"))' paper.html
check "report: the block's rows" test "$(cut -f1 block.txt | tr '\n' ',')" = \
  "campaign,passes,axes,fixed,stopping,chains,by block,floors,repair,refine,fit window,"
check "report: the campaign file's name and path" \
  bash -c "row() { awk -F'\t' -v l=\"\$1\" '\$1 == l {print \$2}' block.txt; }; row campaign | grep -qF 'nagy2017 ($NAGY)'"
while IFS= read -r want; do
  case "$want" in
    Q*|I*|seeds*|N*) where=axes ;;
    target-error*) where=stopping ;;
    *tasks\ in\ all) where=passes ;;
    *) where=repair ;;
  esac
  check "report: $where states '$want' (as the file)" bash -c 'grep -qF -- "$1" <<< "$2"' _ "$want" "$(row "$where")"
done <<< "$expect"
check "report: mu_p of the axes (frictionless)" bash -c 'grep -qF "mu_p = 0 (frictionless)" <<< "$1"' _ "$(row axes)"
check "report: the strain caps (40 and 120)" bash -c 'grep -qE "strain-max 40 \([0-9]+ tasks\), 120 \([0-9]+ tasks\)" <<< "$1"' _ "$(row stopping)"
check "report: the fixed parameters (e, p_y, dt)" \
  bash -c 'grep -qF "restitution 0.5, pressure 0.001 k / d" <<< "$1" && grep -qF "dt-fraction 0.01" <<< "$1"' _ "$(row fixed)"
check "report: no floors in nagy2017" test "$(row floors)" = none
check "report: no refinement in nagy2017" test "$(row refine)" = none
check "report: the file's fit window" \
  bash -c 'grep -qF "0.00031 <= I <= 0.0101, alpha = 0.4 (0.5 for z)" <<< "$1"' _ "$(row 'fit window')"
check "report: the optional pass named" bash -c 'grep -qF "6 (optional, 10)" <<< "$1"' _ "$(row passes)"

CHROMIUM="$(command -v chromium || true)"
if [ -n "$CHROMIUM" ]; then
  # The block's box against the page's width, measured in the browser.
  measure() {  # measure PAGE: "right width height" of #campaign, or "none"
    sed 's|</body>|<script>window.addEventListener("load", function () { var b = document.getElementById("campaign"), r = b \&\& b.getBoundingClientRect(); document.body.setAttribute("data-campaign-box", b ? [Math.ceil(r.right), document.documentElement.clientWidth, b.scrollWidth <= b.clientWidth ? "fits" : "overflows", Math.ceil(r.height)].join(" ") : "none"); });</script></body>|' \
      "$1" > measured.html
    timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --user-data-dir="$TMP/chromium" \
      --window-size=1024,768 --virtual-time-budget=10000 --dump-dom "file://$TMP/measured.html" \
      2> /dev/null | grep -o 'data-campaign-box="[^"]*"' | sed 's/.*="\(.*\)"/\1/'
  }
  read -r right width fits height <<< "$(measure paper.html)"
  echo "campaign block: right edge $right of $width px, $fits, height $height px"
  check "chromium: the block within the page's width at 1024 px" test "${right:-9999}" -le "${width:-0}"
  check "chromium: no cell overflows the block" test "$fits" = fits
  check "chromium: compact (under 600 px high at 1024 px)" test "${height:-9999}" -lt 600
  "$R" report --db paper.db --out plain.html > /dev/null 2>&1
  check "chromium: rodflow report's page has no campaign block" test "$(measure plain.html)" = none
else
  echo "chromium not installed: the in-browser checks skipped"
fi

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
