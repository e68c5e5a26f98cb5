#!/usr/bin/env bash
# Every path of this repository that a tracked file cites (scripts/..., docs/...,
# tests/..., engine/..., jobrunner/..., db/..., config/..., bench/... with a
# file extension) exists. Paths under docs/data/ are left out: they are the
# data files that campaigns write when they run. scripts/test.sh runs it.
# Usage: scripts/check_cites.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -eq 0 ] || { echo "check_cites: unknown argument '$1' (none allowed)" >&2; exit 2; }
missing=()
while IFS= read -r f; do
  [ -e "$f" ] || missing+=("$f")
done < <(git ls-files -z ':!docs/data' | xargs -0 grep -ohE \
  '\b(scripts|docs|tests|engine|jobrunner|db|config|bench)/[A-Za-z0-9_./-]+\.(sh|py|md|cpp|hpp|toml|txt|csv|json|png|sql)\b' \
  2>/dev/null | grep -v '^docs/data/' | sort -u)
if ((${#missing[@]})); then
  echo "check_cites: ${#missing[@]} cited path(s) do not exist:" >&2
  for f in "${missing[@]}"; do
    echo "  $f (cited by: $(git grep -l -F "$f" -- ':!docs/data' | tr '\n' ' '))" >&2
  done
  exit 1
fi
echo "check_cites: every cited path exists"
