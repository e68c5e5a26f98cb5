#!/usr/bin/env bash
# A full disk under the workdir (a small tmpfs, mounted here as root): the
# task's checkpoint and output do not fit. The worker must exit cleanly (0 or
# an error code, never a signal: rc < 128) and the task fail (or be retried)
# with a reason that says "No space left on device". Skips (77) without root
# or without mount.
# Usage: full_disk.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
[ "$(id -u)" -eq 0 ] || { echo "full_disk: SKIP (needs root to mount a tmpfs)"; exit 77; }
TMP="$(mktemp -d)"
mkdir "$TMP/w"
# 64 KiB: the log and the task directory fit, a 150-rod checkpoint (~100 KB) does not.
if ! mount -t tmpfs -o size=64k rodflow-full-disk "$TMP/w"; then
  rm -rf "$TMP"
  echo "full_disk: SKIP (mount -t tmpfs failed)"
  exit 77
fi
trap 'umount "$TMP/w"; rm -rf "$TMP"' EXIT
cd "$TMP"

"$RODFLOW" submit --db full.db --q 2 --inertial 0.1 --seeds 1 --particles 150 \
  --strain-equilibrate 0.2 --strain-average 0.3 --sample-strain 0.02 > /dev/null
"$RODFLOW" worker --db full.db --workdir w --until-empty --quiet 2> worker.err; rc=$?
state="$(sql full.db "select state from tasks where id = 1")"
why="$(sql full.db "select last_error from tasks where id = 1")"
echo "worker rc $rc; last_error: $why"
check "worker exits without a signal (rc $rc)" test "$rc" -lt 128
check "task failed or queued again ($state)" sh -c "[ '$state' = failed ] || [ '$state' = queued ]"
check "reason names the OS error ($why)" sh -c "printf '%s' \"\$1\" | grep -q 'No space left on device'" _ "$why"
check "no result stored" test "$(sql full.db "select count(*) from results")" = 0
check "no partial file left as a checkpoint" test ! -e w/task-1/checkpoint.h5
echo "full_disk: $pass passed, $fails failed"
[ "$fails" -eq 0 ]
