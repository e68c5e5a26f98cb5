#!/usr/bin/env bash
# Issue 11 item 3 measured: the CPU that reaches a given error of mu_c with
# (a) the paper's fixed protocol (warm-start chains, strain 25 / 10 + 5),
#     seeds added at every I point alike until the error is reached, and
# (b) automatic stopping per point (error of mu 0.006) for a first pass,
#     then `rodflow refine` toward the same target.
# Small and fast: spheres, N = 250, I = 10^-1, 10^-1.5, 10^-2 (fits with
# alpha = 0.4 over that range), target error of mu_c 0.004.
# Usage: scripts/refine_vs_fixed.sh [OUTDIR] (default refine-vs-fixed/); about 15 CPU-minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-refine-vs-fixed}"
R="${RODFLOW:-./build/jobrunner/rodflow}"
TARGET=0.004
RANGE=(--i-min 0.0099 --i-max 0.101)
COMMON=(--q 1 --log10-inertial=-1,-1.5,-2 --particles 250 --warm-start)
mkdir -p "$OUT"
# (a) fixed protocol, 6 seeds at every point (the evaluation takes the first k).
"$R" submit --db "$OUT/fixed.db" "${COMMON[@]}" --seeds 1,2,3,4,5,6 --strain-equilibrate 25 \
  --strain-average 5 --strain-equilibrate-warm 10 > /dev/null
nice -n 19 "$R" worker --db "$OUT/fixed.db" --workdir "$OUT/work-fixed" --until-empty --quiet
# (b) automatic stopping, then refine.
"$R" submit --db "$OUT/refine.db" "${COMMON[@]}" --seeds 1 --target-error 0.006 \
  --strain-average 1 --strain-max 30 > /dev/null
RODFLOW="$R" nice -n 19 scripts/refine_campaign.sh "$OUT/refine.db" "$OUT/work-refine" "$TARGET" 0 1 \
  -- "${RANGE[@]}" | tee "$OUT/refine.log"
/usr/bin/python3 - "$OUT" "$TARGET" <<'PY'
import math, sqlite3, sys
out, target = sys.argv[1], float(sys.argv[2])
def points(db, seeds=None):
    con = sqlite3.connect(db)
    q = ("select t.inertial_number, t.seed, r.mu, r.mu_err, r.cpu_seconds from results r "
         "join tasks t on t.id = r.task_id")
    by = {}
    for i, s, mu, e, cpu in con.execute(q):
        if seeds and s > seeds: continue
        by.setdefault(i, []).append((mu, e, cpu))
    return by
def c_error(by):  # as rodflow aggregate: seeds combined, fixed-alpha weighted fit
    S = Sx = Sxx = 0.0
    for i, L in by.items():
        n = len(L); err = math.sqrt(sum(e * e for _, e, _ in L)) / n
        if n >= 3:
            m = sum(v for v, _, _ in L) / n
            sd = math.sqrt(sum((v - m) ** 2 for v, _, _ in L) / (n - 1))
            err = max(err, sd / math.sqrt(n))
        w, x = 1 / err ** 2, i ** 0.4
        S += w; Sx += w * x; Sxx += w * x * x
    return math.sqrt(Sxx / (S * Sxx - Sx * Sx))
cpu = lambda by: sum(c for L in by.values() for _, _, c in L)
print("| protocol | seeds per point | error of mu_c | CPU s |")
print("|---|---|---|---|")
fixed_cpu = None
for k in range(1, 7):
    by = points(out + "/fixed.db", k)
    e = c_error(by)
    print("| fixed 25/10 + 5, uniform | %d | %.4f | %.0f |" % (k, e, cpu(by)))
    if fixed_cpu is None and e <= target: fixed_cpu = cpu(by)
by = points(out + "/refine.db")
seeds = ", ".join("%d at I = %.3g" % (len(L), i) for i, L in sorted(by.items(), reverse=True))
print("| automatic stopping + refine | %s | %.4f | %.0f |" % (seeds, c_error(by), cpu(by)))
if fixed_cpu:
    print("\nTarget %.3g: fixed protocol %.0f CPU s, refine %.0f CPU s: %.2fx less CPU"
          % (target, fixed_cpu, cpu(by), fixed_cpu / cpu(by)))
else:
    print("\nTarget %.3g not reached by the fixed protocol with 6 seeds per point" % target)
PY
