#!/usr/bin/env bash
# Physics and speed of two rodflow binaries on the same inputs, run
# alternately (one core): for each Q, the mean over seeds of mu, phi and Z
# with its standard error, the difference in units of the combined error,
# and the median ratio of shear_particle_steps_per_second. For a change that
# alters the order of floating-point operations (the trajectories then
# differ at rounding level): the averages must agree within their errors.
#
# Usage: scripts/physics_vs_build.sh OLD_BINARY NEW_BINARY [--q "1 2"] [--seeds 6]
#          [--particles 300] [--inertial 0.05] [--strains "3 5"] [--cpu 1]
set -euo pipefail
OLD="$1"; NEW="$2"; shift 2
QS="1 2"; SEEDS=6; N=300; I=0.05; STRAINS="3 5"; CPU=1
while (($#)); do
  case "$1" in
    --q) QS="$2"; shift 2 ;;
    --seeds) SEEDS="$2"; shift 2 ;;
    --particles) N="$2"; shift 2 ;;
    --inertial) I="$2"; shift 2 ;;
    --strains) STRAINS="$2"; shift 2 ;;
    --cpu) CPU="$2"; shift 2 ;;
    *) echo "physics_vs_build: unknown option '$1'" >&2; exit 2 ;;
  esac
done
read -r SE SA <<< "$STRAINS"
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT
for q in $QS; do
  for s in $(seq 1 "$SEEDS"); do
    for which in old new; do
      bin="$OLD"; [ "$which" = new ] && bin="$NEW"
      taskset -c "$CPU" "$bin" run --q "$q" --inertial "$I" --particles "$N" --seed "$s" \
        --strain-equilibrate "$SE" --strain-average "$SA" --json --quiet > "$OUT/$which-$q-$s.json"
    done
  done
done
/usr/bin/python3 - "$OUT" "$QS" "$SEEDS" <<'EOF'
import json, math, statistics, sys
out, qs, seeds = sys.argv[1], sys.argv[2].split(), int(sys.argv[3])
print("| Q | quantity | old | new | difference / error |")
print("|---|---|---|---|---|")
speed = []
for q in qs:
    runs = {w: [json.load(open(f"{out}/{w}-{q}-{s}.json")) for s in range(1, seeds + 1)]
            for w in ("old", "new")}
    for qty in ("mu", "phi", "z"):
        stats = {}
        for w, rs in runs.items():
            xs = [r[qty] for r in rs]
            stats[w] = (statistics.mean(xs), statistics.stdev(xs) / math.sqrt(len(xs)))
        (mo, eo), (mn, en) = stats["old"], stats["new"]
        print(f"| {q} | {qty} | {mo:.4f} ± {eo:.4f} | {mn:.4f} ± {en:.4f} | "
              f"{(mn - mo) / math.hypot(eo, en):+.1f} |")
    ratio = statistics.median(n["shear_particle_steps_per_second"] / o["shear_particle_steps_per_second"]
                              for o, n in zip(runs["old"], runs["new"]))
    speed.append((q, ratio))
for q, r in speed:
    print(f"Q = {q}: median speed ratio new / old (shear phase, alternating runs): {r:.3f}")
EOF
