#!/usr/bin/env bash
# The table of the systematics of the headline curve (issue 28, item 4;
# docs/systematics.md): how much the difference mu(2) - mu(1) (and
# mu(1.05) - mu(1), phi(1), Z(1), N1(2)) moves when one condition of the
# simulation changes, each condition at I = 10^-2.5 from fresh packings
# (docs/verdicts.md says how a shift measured at fixed I is carried to mu_c,
# and under which assumption).
#
# The study is config/campaigns/systematics.toml (item 4's b, c, d, f), with
# config/campaigns/systematics-protocol.toml (4a) and systematics-damping.toml
# (4e) beside it; they run as campaign files:
#   rodflow campaign plan|run|status config/campaigns/systematics.toml --db DB
#   (docs/guide/campaign-files.md#the-systematics). This script ran the first
#   study as a shell loop before the campaign file existed; its 28 tasks are
#   the file's, hash for hash (tests/integration/campaign_file.sh finds the
#   committed docs/data/systematics.csv done in the file's plan), and the loop
#   is retired: what is left here is the table.
#
# Usage: scripts/systematics.sh [table]
#   The committed data (the three files' data: docs/data/systematics.csv,
#   systematics-protocol.csv and -damping.csv, where they exist) loaded into a
#   fresh database (`rodflow campaign import`), the shifts against the baseline
#   (scripts/systematics_table.py) and the fit's rows (item 4g,
#   scripts/fit_systematics.sh), written to docs/systematics.md.
# Environment: RODFLOW (default build/jobrunner/rodflow, built), OUT (the
#   table's database and its parts; default systematics/, not in git),
#   DB (a campaign's database to read instead of the committed data, e.g. of
#   a run in progress; copied, never written).
set -euo pipefail
cd "$(dirname "$0")/.."
CMD="${1:-table}"
if [ "$CMD" != table ]; then
  echo "systematics.sh: command '$CMD' is not allowed: table (the study runs as" \
    "'rodflow campaign run config/campaigns/systematics.toml --db DB')" >&2
  exit 2
fi
OUT="${OUT:-systematics}"
if [ -z "${RODFLOW:-}" ]; then
  scripts/setup.sh build >/dev/null
  RODFLOW=build/jobrunner/rodflow
fi
R="$RODFLOW"
mkdir -p "$OUT"
TABLE_DB="$OUT/table.db"
rm -f "$TABLE_DB" "$TABLE_DB-wal" "$TABLE_DB-shm"
extra=()
with=()
for f in docs/data/systematics-protocol.csv docs/data/systematics-damping.csv; do
  [ -f "$f" ] || continue
  extra+=("$f")
  with+=(--with "$f")
done
if [ -n "${DB:-}" ]; then
  [ -f "$DB" ] || { echo "systematics.sh: DB='$DB' does not exist" >&2; exit 2; }
  sqlite3 "$DB" ".backup '$TABLE_DB'"
  for f in "${extra[@]}"; do "$R" import-results --db "$TABLE_DB" "$f" > /dev/null; done
  NAME="$DB"
else
  # The committed results as done tasks, then the files' other tasks queued
  # (nothing runs), so that the table counts what is still to run.
  "$R" campaign import config/campaigns/systematics.toml "${extra[@]}" --db "$TABLE_DB" \
    > /dev/null 2>&1
  for f in systematics systematics-protocol systematics-damping; do
    "$R" campaign submit "config/campaigns/$f.toml" --db "$TABLE_DB" > /dev/null
  done
  NAME=docs/data/systematics.csv
fi
/usr/bin/python3 scripts/systematics_table.py --db "$TABLE_DB" --name "$NAME" "${with[@]}" \
  --out "$OUT/runs.md"
RODFLOW="$R" scripts/fit_systematics.sh --out "$OUT/fits.md"
{ cat "$OUT/runs.md"
  printf '\n## The fit (item 4g): the committed paper campaign under each fit\n\n'
  printf 'Written by `scripts/fit_systematics.sh` (one `rodflow aggregate` per row on a copy of '
  printf 'the campaign database; nothing is run). chi2/dof above 3 is flagged.\n\n'
  cat "$OUT/fits.md"; } > docs/systematics.md
echo "systematics.sh: docs/systematics.md written"
