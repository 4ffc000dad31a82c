#!/bin/sh
# The deterministic columns of `tables` and the full 33 fps `frontier` on the default data (sizes, QCPs,
# grids, DEF, errors; scripts/deterministic-columns) against those the commit before the codebase
# redesign wrote (tests/fixtures/deterministic/, made by 4733123's binary).
# Usage: deterministic_output.sh BAPBENCH SOURCE_DIR WORK_DIR
set -eu
bin=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
# One timed repetition and no meters: the checked columns do not depend on timing.
"$bin" tables --progress never --min-reps 1 --min-time 0 --meters none --out "$work/tables" > "$work/tables.log"
"$bin" frontier --no-plots --progress never --min-time 0 --min-reps 1 --out "$work/frontier33" > "$work/frontier33.log"
status=0
python3 "$src/scripts/deterministic-columns" "$work/tables" --against "$src/tests/fixtures/deterministic/tables.txt.gz" || status=1
python3 "$src/scripts/deterministic-columns" "$work/frontier33" --against "$src/tests/fixtures/deterministic/frontier33.txt.gz" || status=1
exit $status
