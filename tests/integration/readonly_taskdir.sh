#!/usr/bin/env bash
# A read-only task directory: the task fails with a message that carries the
# OS reason ("Read-only file system" or "Permission denied"), not only
# "cannot create HDF5 file". As root the directory is a read-only bind mount
# (root ignores permission bits); otherwise chmod 555. Skips (77) if root
# cannot bind-mount.
# Usage: readonly_taskdir.sh path/to/rodflow
set -uo pipefail
source "$(cd "$(dirname "$0")" && pwd)/harness.sh"
RODFLOW="$(realpath "$1")"
TMP="$(mktemp -d)"
mkdir -p "$TMP/w/task-1"
if [ "$(id -u)" -eq 0 ]; then
  if ! { mount --bind "$TMP/w/task-1" "$TMP/w/task-1" &&
         mount -o remount,bind,ro "$TMP/w/task-1"; }; then
    umount "$TMP/w/task-1" 2>/dev/null
    rm -rf "$TMP"
    echo "readonly_taskdir: SKIP (cannot bind-mount read-only)"
    exit 77
  fi
  trap 'umount "$TMP/w/task-1"; rm -rf "$TMP"' EXIT
else
  chmod 555 "$TMP/w/task-1"
  trap 'chmod 755 "$TMP/w/task-1"; rm -rf "$TMP"' EXIT
fi
cd "$TMP"

"$RODFLOW" submit --db ro.db --q 1 --inertial 0.1 --seeds 1 --particles 100 \
  --strain-equilibrate 0.1 --strain-average 0.1 --sample-strain 0.02 > /dev/null
"$RODFLOW" worker --db ro.db --workdir w --until-empty --quiet --max-attempts 1 2> worker.err; rc=$?
why="$(sql ro.db "select last_error from tasks where id = 1")"
echo "worker rc $rc; last_error: $why"
check "worker exits without a signal (rc $rc)" test "$rc" -lt 128
check "task failed ($(sql ro.db "select state from tasks where id = 1"))" \
  test "$(sql ro.db "select state from tasks where id = 1")" = failed
check "reason names the file and the OS error ($why)" sh -c \
  "printf '%s' \"\$1\" | grep -qE 'w/task-1/.*: (Read-only file system|Permission denied)'" _ "$why"
echo "readonly_taskdir: $pass passed, $fails failed"
[ "$fails" -eq 0 ]
