#!/usr/bin/env bash
# Numerical stability stress test: runs the corners of the parameter space
# (strain 1.5 + 1 each) and prints a table. Each case must either run
# stably (exit 0, finite results, sigma_yy within 5 % of -p_y, kinetic energy
# per particle below p_y d^3) or stop with the blow-up guard's error (exit
# 3) or be refused (exit 2) -- never write a garbage result. The same
# corners run as the ctest group `ctest -L stress` (tests/engine/sim/test_stress.cpp).
# Usage: scripts/stress_test.sh [path/to/rodflow]   (exit 1 if a case misbehaves)
set -uo pipefail
cd "$(dirname "$0")/.."
RODFLOW="${1:-build/jobrunner/rodflow}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
SHORT=(--strain-equilibrate 1.5 --strain-average 1 --quiet --json)
bad=0
printf '| case | outcome | detail |\n|---|---|---|\n'
run_case() {  # run_case NAME ARGS...
  local name="$1"; shift
  local out="$TMP/out.json" err="$TMP/err.txt"
  timeout 600 "$RODFLOW" run "${SHORT[@]}" "$@" > "$out" 2> "$err"
  local rc=$?
  local detail outcome
  if [ $rc -eq 0 ]; then
    if grep -qE '\bnull\b|nan|inf' "$out"; then
      outcome="GARBAGE"; detail="non-finite value in the result"; bad=$((bad + 1))
    else
      local syy py ratio mu phi ke
      syy=$(grep '"syy":' "$out" | head -1 | sed 's/.*: *//; s/,//')
      py=$(printf '%s\n' "$@" | grep -A1 -- '--pressure' | tail -1)
      [ -z "$py" ] || [ "$py" = "--pressure" ] && py=1e-3
      ratio=$(awk -v s="$syy" -v p="$py" 'BEGIN { printf "%.3g", -s / p }')
      mu=$(grep '"mu":' "$out" | sed 's/.*: *//; s/,//')
      phi=$(grep '"phi":' "$out" | sed 's/.*: *//; s/,//')
      ke=$(grep '"ke":' "$out" | sed 's/.*: *//; s/,//')
      detail=$(awk -v m="$mu" -v f="$phi" -v r="$ratio" -v k="$ke" -v p="$py" \
        'BEGIN { printf "mu %.3g, phi %.3g, -sigma_yy/p_y %s, ke/p_y %.2g", m, f, r, k / p }')
      if printf '%s\n' "$@" | grep -q -- '--volume-fraction'; then
        outcome="stable (volume control)"
      elif printf '%s ' "$@" | grep -q -- '--restitution 1 ' &&
           awk -v r="$ratio" 'BEGIN { exit !(r > 0.85 && r < 1.15) }'; then
        outcome="stable, heating (e = 1 dissipates nothing: no steady state)"
      elif ! awk -v r="$ratio" 'BEGIN { exit !(r > 0.95 && r < 1.05) }'; then
        outcome="sigma_yy NOT HELD"; bad=$((bad + 1))
      elif ! awk -v k="$ke" -v p="$py" 'BEGIN { exit !(k < p) }'; then
        outcome="kinetic energy NOT BOUNDED"; bad=$((bad + 1))
      else
        outcome="stable"
      fi
    fi
  elif [ $rc -eq 3 ]; then
    outcome="blow-up reported"; detail="$(grep -v warning "$err" | head -c 160 | tr '\n' ' ')"
    if [ -s "$out" ]; then outcome="GARBAGE"; detail="result written despite blow-up"; bad=$((bad + 1)); fi
  elif [ $rc -eq 2 ]; then
    outcome="refused"; detail="$(grep -v warning "$err" | head -c 160 | tr '\n' ' ')"
  else
    outcome="ERROR rc=$rc"; detail="$(tail -c 160 "$err" | tr '\n' ' ')"; bad=$((bad + 1))
  fi
  printf '| %s | %s | %s |\n' "$name" "$outcome" "$detail"
}
run_case "spheres I = 0.3" --q 1 --inertial 0.3 --particles 200
run_case "rods Q = 2, I = 0.3" --q 2 --inertial 0.3 --particles 300
run_case "spheres I = 1e-3 (strain 0.5 + 0.3)" --q 1 --inertial 1e-3 --particles 200 \
  --strain-equilibrate 0.5 --strain-average 0.3
run_case "dt = t_c/25" --q 1 --inertial 0.1 --particles 200 --dt-fraction 0.04
run_case "dt = t_c/5" --q 1 --inertial 0.1 --particles 200 --dt-fraction 0.2
run_case "dt = t_c/4" --q 1 --inertial 0.1 --particles 200 --dt-fraction 0.25
run_case "rods Q = 2, dt = t_c/5" --q 2 --inertial 0.1 --particles 300 --dt-fraction 0.2
run_case "rods Q = 2, dt = t_c/4" --q 2 --inertial 0.1 --particles 300 --dt-fraction 0.25
run_case "dt = t_c/3" --q 1 --inertial 0.1 --particles 200 --dt-fraction 0.333
run_case "e = 0.05" --q 1 --inertial 0.1 --particles 200 --restitution 0.05
run_case "e = 1 (no damping)" --q 1 --inertial 0.1 --particles 200 --restitution 1
run_case "rods Q = 2, e = 1" --q 2 --inertial 0.1 --particles 300 --restitution 1
run_case "p_y = 1e-5" --q 1 --inertial 0.1 --particles 200 --pressure 1e-5
run_case "p_y = 1e-1" --q 1 --inertial 0.1 --particles 200 --pressure 1e-1
run_case "p_y = 0.5, dt = t_c/4" --q 1 --inertial 0.1 --particles 200 --pressure 0.5 --dt-fraction 0.25
run_case "Q = 6" --q 6 --inertial 0.1 --particles 500
run_case "N = 50 spheres" --q 1 --inertial 0.1 --particles 50
run_case "N = 20000 spheres (strain 0.3 + 0.2)" --q 1 --inertial 0.1 --particles 20000 \
  --strain-equilibrate 0.3 --strain-average 0.2
run_case "box barely larger (Q = 3, N = 250)" --q 3 --inertial 0.1 --particles 250
run_case "box too small after compression (Q = 3, N = 130)" --q 3 --inertial 0.1 --particles 130
run_case "box too small (Q = 3, N = 100)" --q 3 --inertial 0.1 --particles 100
run_case "overcompressed, phi = 0.85" --q 1 --inertial 0.1 --particles 200 --volume-fraction 0.85
echo
echo "$bad case(s) misbehaved"
test $bad -eq 0
