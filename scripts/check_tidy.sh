#!/usr/bin/env bash
# The bug check of the C++ sources: clang-tidy (Debian's clang-tidy package)
# with the checks of .clang-tidy (bugs, not style) over every tracked .cpp
# file of engine/, db/, jobrunner/, bench/ and tests/ (and the project's
# headers they include), each compiled as the build's compile_commands.json
# says: configure the build first (scripts/setup.sh). Any finding fails the
# check (warnings are errors): it exits 1 and names them; 2 when clang-tidy
# or compile_commands.json is missing. It changes nothing. It takes 10 to 20
# minutes on 2 cores, so it is not in scripts/test.sh: `ctest -L lint` runs it.
# Usage: scripts/check_tidy.sh [build-dir] [-j N]
#   build-dir: the configured build (default $BUILD_DIR, else build/ of the
#   repository); -j N: files checked at once (default nproc)
set -euo pipefail
BUILD="${BUILD_DIR:-}"
JOBS=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    -j) [ $# -ge 2 ] || { echo "check_tidy: -j needs a number" >&2; exit 2; }
        JOBS="$2"; shift 2 ;;
    -j*) JOBS="${1#-j}"; shift ;;
    -*) echo "check_tidy: unknown argument '$1' (allowed: [build-dir] [-j N])" >&2; exit 2 ;;
    *) BUILD="$1"; shift ;;
  esac
done
case "$JOBS" in
  '' | *[!0-9]* | 0) echo "check_tidy: -j wants a positive number, not '$JOBS'" >&2; exit 2 ;;
esac
# A build directory given is taken from where the script is called.
[ -z "$BUILD" ] || BUILD=$(cd "$BUILD" 2>/dev/null && pwd -P || echo "$BUILD")
cd "$(dirname "$0")/.."
ROOT=$(pwd -P)
BUILD="${BUILD:-$ROOT/build}"

TIDY=$(command -v clang-tidy || command -v clang-tidy-14 || true)
if [ -z "$TIDY" ]; then
  echo "check_tidy: clang-tidy not found (Debian package clang-tidy: apt-get install clang-tidy)" >&2
  exit 2
fi
DB="$BUILD/compile_commands.json"
if [ ! -f "$DB" ]; then
  echo "check_tidy: $DB not found: configure the build first (scripts/setup.sh," \
    "or cmake -S . -B <build-dir> -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)" >&2
  exit 2
fi

# The tracked sources that the build compiles (a build without tests or
# benchmarks has no compile command for theirs: they are named, not checked).
mapfile -t tracked < <(git ls-files 'engine/*.cpp' 'db/*.cpp' 'jobrunner/*.cpp' 'bench/*.cpp' \
  'tests/*.cpp')
compiled=$(sed -n 's/^ *"file": *"\(.*\)",\{0,1\} *$/\1/p' "$DB")
files=() skipped=()
for f in "${tracked[@]}"; do
  if grep -qxF "$ROOT/$f" <<< "$compiled"; then files+=("$f"); else skipped+=("$f"); fi
done
if ((${#skipped[@]})); then
  echo "check_tidy: not in $DB, not checked (${#skipped[@]}):" >&2
  printf '  %s\n' "${skipped[@]}" >&2
fi
if ((${#files[@]} == 0)); then
  echo "check_tidy: $DB compiles none of the project's sources" >&2
  exit 2
fi

# One clang-tidy per file, JOBS at a time, each into its own log; the log of
# a file with findings (or that clang cannot compile) is kept as .failed.
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
export TIDY BUILD logs
printf '%s\n' "${files[@]}" | xargs -P "$JOBS" -I{} sh -c '
  log="$logs/$(printf %s "$1" | tr / _).log"
  "$TIDY" -p "$BUILD" --quiet --warnings-as-errors="*" "$1" > "$log" 2>&1 || mv "$log" "$log.failed"
' sh {} || true

failed=("$logs"/*.failed)
if [ -e "${failed[0]}" ]; then
  # The full messages, then each finding once (a header's finding is
  # reported by every file that includes it).
  cat "${failed[@]}" | grep -v -E '^[0-9]+ (warnings?|errors?) (generated|treated as errors)\.?$' \
    | sed "s|$ROOT/||g" >&2
  findings=$(cat "${failed[@]}" | grep -E ': (warning|error): ' | sed "s|$ROOT/||g" | sort -u)
  count=$(grep -c . <<< "$findings" || true)
  echo >&2
  echo "check_tidy: ${count} clang-tidy finding(s) in ${#failed[@]} of ${#files[@]} files;" \
    "fix each, or suppress a false positive where it is with NOLINT(check-name) and the reason" \
    "(.clang-tidy lists the checks):" >&2
  printf '  %s\n' "$findings" >&2
  exit 1
fi
echo "check_tidy: ${#files[@]} C++ files, no finding of the checks of .clang-tidy"
