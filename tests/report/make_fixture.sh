#!/usr/bin/env bash
# The browser tests' runs, made once per ctest run: `tables` on jog (33 fps only) and on the default
# clips (both rates, with the frontier), each with few repetitions (the page's shape, not its timings,
# is under test).  usage: make_fixture.sh BAPBENCH OUT_DIR
set -euo pipefail
if [ "${BAPBENCH_BROWSER_TESTS:-}" != 1 ]; then
  echo "skipped: the browser tests run with BAPBENCH_BROWSER_TESTS=1 (.ci/run)"
  exit 77
fi
bapbench=$1 out=$2
rm -rf "$out"
mkdir -p "$out"
quick=(--min-reps 8 --min-time 0 --max-time 0.05 --meters none --decode-rounds 1 --progress never)
"$bapbench" tables --no-native --clips jog "${quick[@]}" --out "$out/jog" >/dev/null
"$bapbench" tables "${quick[@]}" --out "$out/default" >/dev/null
echo "fixture runs in $out: jog, default"
