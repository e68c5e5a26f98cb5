#!/usr/bin/env bash
# The fit's part of the systematics of the headline curve (issue 28, item 4g):
# mu_c(2) - mu_c(1), mu_c(1.05) - mu_c(1), phi_c(1), Z_c(1) and N1_c(2) of the
# committed paper campaign (docs/data/paper-campaign.csv) under each fit:
# alpha = 0.4 (the paper's; 0.5 for Z), alpha = 0.5, alpha free, and the
# window without I = 10^-2 or without I = 10^-3.5. Each row is one
# `rodflow aggregate` on a copy of the campaign's database; nothing is run.
# Usage: scripts/fit_systematics.sh [--out FILE.md]   (default: stdout)
# Environment: RODFLOW (default build/jobrunner/rodflow).
set -euo pipefail
cd "$(dirname "$0")/.."
OUTFILE=""
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUTFILE="$2"; shift 2 ;;
    *) echo "fit_systematics.sh: unknown argument '$1' (allowed: --out FILE)" >&2; exit 2 ;;
  esac
done
R="${RODFLOW:-build/jobrunner/rodflow}"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$R" import-results --db "$T/c.db" docs/data/paper-campaign.csv > /dev/null
fit() {  # fit NAME FIT(fixed|free) OPTIONS...
  local name="$1" kind="$2"; shift 2
  cp "$T/c.db" "$T/f.db"
  "$R" aggregate --db "$T/f.db" "$@" > /dev/null
  sqlite3 -separator '|' "$T/f.db" \
    "select '$name', '$kind', q, quantity, value, error, alpha, reduced_chi2, points from curves
     where fit = '$kind' and quantity in ('mu', 'n1', 'phi', 'z')" >> "$T/rows.txt"
}
: > "$T/rows.txt"
W=(--i-min 3.1e-4 --i-max 1.01e-2)
fit "alpha 0.4 (Z 0.5), 10^-3.5..10^-2, as the paper" fixed "${W[@]}"
fit "alpha 0.5 (Z 0.5)" fixed "${W[@]}" --alpha 0.5
fit "alpha 0.3 (Z 0.4)" fixed "${W[@]}" --alpha 0.3 --alpha-z 0.4
fit "alpha free" free "${W[@]}"
fit "alpha 0.4, without 10^-2" fixed --i-min 3.1e-4 --i-max 3.2e-3
fit "alpha 0.4, without 10^-3.5" fixed --i-min 9e-4 --i-max 1.01e-2
/usr/bin/python3 - "$T/rows.txt" > "$T/table.md" <<'PY'
import collections, math, sys
rows = collections.OrderedDict()
for line in open(sys.argv[1]):
    name, kind, q, qty, v, e, a, chi2, n = line.rstrip("\n").split("|")
    rows.setdefault(name, {})[(round(float(q), 4), qty)] = (float(v), float(e), float(chi2 or 0), int(n))
def get(d, q, qty):
    return d.get((q, qty))
def diff(d, qa, qb, qty="mu"):
    a, b = get(d, qa, qty), get(d, qb, qty)
    if not a or not b:
        return None
    return (a[0] - b[0], math.hypot(a[1], b[1]))
def pm(x, digits=4):
    return "—" if x is None else f"{x[0]:+.{digits}f} ± {x[1]:.{digits}f}"
def val(x, digits=4):
    return "—" if x is None else f"{x[0]:.{digits}f} ± {x[1]:.{digits}f}"
print("| fit | mu_c(2) - mu_c(1) | mu_c(1.05) - mu_c(1) | phi_c(1) | Z_c(1) | N1_c(2)/p_y | chi2/dof of mu at Q = 1, 2 |")
print("|---|---|---|---|---|---|---|")
for name, d in rows.items():
    m1, m2 = get(d, 1.0, "mu"), get(d, 2.0, "mu")
    chi = (f"{m1[2]:.2g}, {m2[2]:.2g}" + (" (> 3)" if max(m1[2], m2[2]) > 3 else "")) if m1 and m2 else "—"
    print(f"| {name} | {pm(diff(d, 2.0, 1.0))} | {pm(diff(d, 1.05, 1.0))} | "
          f"{val(get(d, 1.0, 'phi'), 5)} | {val(get(d, 1.0, 'z'), 3)} | {val(get(d, 2.0, 'n1'), 4)} | {chi} |")
PY
if [ -n "$OUTFILE" ]; then cp "$T/table.md" "$OUTFILE"; else cat "$T/table.md"; fi
