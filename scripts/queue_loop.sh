# Sourced by the campaign scripts that run a queue one task at a time and
# commit its finished results as data (scripts/campaign_data.sh,
# scripts/systematics.sh, scripts/step_response.sh): the pieces of their loop
# that are the same.
# Each function takes the rodflow binary R and the database DB from the caller.

# parse_commit_option SCRIPT ARG...: the loops' one option, --commit, sets
# COMMIT=1 (else 0); anything else is refused, naming SCRIPT.
parse_commit_option() {
  local script="$1"; shift
  COMMIT=0
  while [ $# -gt 0 ]; do
    case "$1" in
      --commit) COMMIT=1; shift ;;
      *) echo "$script: unknown argument '$1' (allowed: --commit)" >&2; exit 2 ;;
    esac
  done
}

# The number of tasks still to run (queued or running).
queue_left() {
  sqlite3 "$DB" "select count(*) from tasks where state in ('queued', 'running')"
}

# commit_data NAME PATH...: commit the data files as "NAME: N task(s) done",
# retrying while a concurrent git command holds the index.
commit_data() {
  local name="$1"; shift
  local n try
  n=$(sqlite3 "$DB" "select count(*) from tasks where state = 'done'")
  for try in 1 2 3 4 5; do
    if git add "$@" && git commit -q -m "$name: $n task(s) done" -- "$@"; then
      return 0
    fi
    sleep 5
  done
}

# stop_if_failed SCRIPT: with a failed task, print the status and exit 1.
stop_if_failed() {
  local failed
  failed=$(sqlite3 "$DB" "select count(*) from tasks where state = 'failed'")
  if [ "$failed" -gt 0 ]; then
    "$R" status --db "$DB" >&2
    echo "$1: $failed task(s) failed (above); stopping" >&2
    exit 1
  fi
}

# export_data PATH: the done tasks' results written to PATH (a committed
# CSV) through a new file renamed over it, so that a kill mid-export never
# leaves the committed file cut short (and no --force is needed: any build).
export_data() {
  rm -f "$1.new"
  "$R" export-results --db "$DB" --out "$1.new" && mv "$1.new" "$1"
}
