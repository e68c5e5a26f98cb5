#!/usr/bin/env bash
# The fit's part of the systematics of the headline curve (issue 28, item 4g):
# mu_c(2) - mu_c(1), mu_c(1.05) - mu_c(1), phi_c(1), Z_c(1) and N1_c(2) of the
# committed paper campaign (docs/data/paper-campaign.csv) under each fit:
# alpha = 0.4 (the paper's; 0.5 for Z), alpha = 0.5, alpha free, and the
# window without I = 10^-2 or without I = 10^-3.5. Each row is one
# `rodflow aggregate` on a copy of the campaign's database; nothing is run.
# The last row shares one free exponent between Q = 1 and Q = 2: the fixed
# fit at each alpha of a grid (0.20 to 1.00 by 0.05), the two fits' chi2
# summed, its minimum alpha* and the interval where the sum is within 1 of
# it; mu_c(2) - mu_c(1) at alpha*, its error the fit's and half the spread of
# the difference over that interval in quadrature (mu only).
# Usage: scripts/fit_systematics.sh [--out FILE.md] [--data CSV]
#   --data: the campaign data to fit (default docs/data/paper-campaign.csv).
# Environment: RODFLOW (default build/jobrunner/rodflow).
set -euo pipefail
cd "$(dirname "$0")/.."
OUTFILE=""
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUTFILE="$2"; shift 2 ;;
    --data) DATA="$2"; shift 2 ;;
    *) echo "fit_systematics.sh: unknown argument '$1' (allowed: --out FILE, --data CSV)" >&2
       exit 2 ;;
  esac
done
R="${RODFLOW:-build/jobrunner/rodflow}"
DATA="${DATA:-docs/data/paper-campaign.csv}"
[ -f "$DATA" ] || { echo "fit_systematics.sh: --data '$DATA' does not exist" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$R" import-results --db "$T/c.db" "$DATA" > /dev/null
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
# The shared free exponent: a profile over alpha (mu at Q = 1 and 2).
: > "$T/profile.txt"
for a in $(seq 0.20 0.05 1.00); do
  cp "$T/c.db" "$T/f.db"
  "$R" aggregate --db "$T/f.db" "${W[@]}" --alpha "$a" > /dev/null
  sqlite3 -separator '|' "$T/f.db" \
    "select $a, q, value, error, reduced_chi2, points from curves
     where fit = 'fixed' and quantity = 'mu' and q in (1, 2)" >> "$T/profile.txt"
done
/usr/bin/python3 - "$T/rows.txt" "$T/profile.txt" > "$T/table.md" <<'PY'
import collections, math, sys
rows = collections.OrderedDict()
profile = collections.defaultdict(dict)
for line in open(sys.argv[2]):
    a, q, v, e, chi2, n = line.rstrip("\n").split("|")
    profile[round(float(a), 2)][round(float(q), 4)] = (float(v), float(e), float(chi2 or 0), int(n))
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
# The shared exponent's row: chi2 summed over both Q (reduced chi2 x dof).
prof = {a: d for a, d in profile.items() if 1.0 in d and 2.0 in d}
if prof:
    tot = {a: sum(d[q][2] * max(d[q][3] - 2, 0) for q in (1.0, 2.0)) for a, d in prof.items()}
    best = min(tot, key=tot.get)
    inside = [a for a in tot if tot[a] <= tot[best] + 1.0]
    dd = {a: prof[a][2.0][0] - prof[a][1.0][0] for a in prof}
    err = math.hypot(prof[best][2.0][1], prof[best][1.0][1])
    half = (max(dd[a] for a in inside) - min(dd[a] for a in inside)) / 2
    edge = " (the interval reaches the grid's edge)" if min(inside) == min(tot) or max(inside) == max(tot) else ""
    print(f"| alpha shared by Q = 1 and 2, free: {best:.2f} [{min(inside):.2f}, {max(inside):.2f}]{edge}, "
          f"sum of chi2 {tot[best]:.3g} | {pm((dd[best], math.hypot(err, half)))} | — | — | — | — | — |")
PY
if [ -n "$OUTFILE" ]; then cp "$T/table.md" "$OUTFILE"; else cat "$T/table.md"; fi
