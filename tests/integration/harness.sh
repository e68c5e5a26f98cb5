# Shared by the integration test scripts: `check NAME COMMAND...` counts a
# passed or failed check (printing the failed ones), `sql DB QUERY` reads a
# database. The script prints "$pass passed, $fails failed" at its end.
fails=0
pass=0
check() {  # check NAME COMMAND...
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else echo "FAIL: $name"; fails=$((fails + 1)); fi
}
sql() { sqlite3 -batch -noheader "$@"; }
