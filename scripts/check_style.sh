#!/usr/bin/env bash
# The house style of the C++ sources: every tracked .cpp/.hpp file formatted
# as .clang-format says (clang-format, Debian's clang-format package).
# scripts/test.sh runs it before the tests; it changes nothing.
# Usage: scripts/check_style.sh [--fix]   (--fix: format the files in place)
set -euo pipefail
cd "$(dirname "$0")/.."
FORMAT=$(command -v clang-format || command -v clang-format-14 || true)
if [ -z "$FORMAT" ]; then
  echo "check_style: clang-format not found (Debian package clang-format)" >&2
  exit 2
fi
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if [ "${1:-}" = --fix ]; then
  "$FORMAT" -i "${files[@]}"
  exit 0
fi
[ $# -eq 0 ] || { echo "check_style: unknown argument '$1' (allowed: --fix)" >&2; exit 2; }
bad=()
for f in "${files[@]}"; do
  "$FORMAT" --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  echo "check_style: ${#bad[@]} file(s) not formatted as .clang-format says (scripts/check_style.sh --fix):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check_style: ${#files[@]} C++ files formatted as .clang-format says"
