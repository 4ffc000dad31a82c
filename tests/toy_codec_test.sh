#!/usr/bin/env bash
# The proof that a codec is its folder and one row (docs/adding-a-codec.md): a tree built with the toy
# codec of tests/fixtures/toy_codec/ (its folder's CMakeLists.txt and bap_codec() line, nothing else)
# lists it in `codecs --json`, sweeps it in the frontier, gives it a Table 2 row, fuzzes it and profiles it.
# Usage: toy_codec_test.sh SOURCE_DIR TREE (TREE is the build tree, e.g. build-toy/ beside build/: at build/'s
# depth, ccache with base_dir set reuses build/'s objects; the test's outputs go to TREE/toy-out/)
set -euo pipefail
src=$1 b=$2
mkdir -p "$b"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
if [ ! -f "$b/build.ninja" ]; then
  cmake -S "$src" -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBAPBENCH_TESTS=OFF -DBAPBENCH_MICRO=OFF \
    -DBAPBENCH_EXTRA_CODEC_DIRS=tests/fixtures/toy_codec "${launcher[@]}" >/dev/null
fi
cmake --build "$b" -j2 --target bapbench bapbench_profile toy_fuzz_targets >"$b/build.log" 2>&1 ||
  { tail -20 "$b/build.log" >&2; exit 1; }
bin=$b/bench/bapbench
fail() { echo "toy codec: $*" >&2; exit 1; }
out=$b/toy-out
rm -rf "$out"
mkdir -p "$out"

"$bin" codecs --json | python3 -c '
import json, sys
toy = [c for c in json.load(sys.stdin) if c["name"] == "toy"]
assert toy, "toy is not in codecs --json"
assert toy[0]["extension"] == ".toy" and toy[0]["frontier_points"] == 3, toy[0]
assert [r["label"] for r in toy[0]["study_rows"]] == ["toy"], toy[0]["study_rows"]
' || fail "codecs --json"

# A round trip through the CLI, found by its magic.
"$bin" encode "$src/data/02_03.amc" --codec toy -o "$out/jog.toy" >/dev/null || fail "encode"
"$bin" decode "$out/jog.toy" --skeleton "$src/data/02.asf" -o "$out/jog.amc" >/dev/null || fail "decode"

# The frontier sweeps its grid; Table 2 has its row, its decode timed beside the others'.
"$bin" frontier --clips jog --fps 33 --codecs toy,mpeg4 --no-plots --progress never --min-reps 1 --min-time 0 \
  --out "$out/frontier" >/dev/null || fail "frontier"
python3 - "$out/frontier/frontier.csv" <<'PY' || fail "frontier rows"
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1], newline="")) if r["codec"] == "toy"]
assert len(rows) == 3, f"{len(rows)} toy rows in the frontier, not 3"
PY
"$bin" tables --clips jog --no-native --no-frontier --no-closed-loop --max-nd-values 2 --min-reps 1 --min-time 0 \
  --meters none --progress never --out "$out/tables" >/dev/null || fail "tables"
python3 - "$out/tables/fps33/table2.csv" "$out/tables/fps33/samples.csv" <<'PY' || fail "Table 2"
import csv, sys
t2 = list(csv.DictReader(open(sys.argv[1], newline="")))
assert int(t2[0]["toy_bytes"]) > 0 and t2[0]["toy_decode_cost_per_frame"], "no toy row in Table 2"
codecs = {r["codec"] for r in csv.DictReader(open(sys.argv[2], newline=""))}
assert "toy" in codecs, "toy's decode was not timed"
PY

# The fuzz harness has a target for it; the profile driver decodes it.
"$b/extra_codecs/tests_fixtures_toy_codec/toy_fuzz_targets" | grep -qx toy || fail "no fuzz target"
"$b/bench/bapbench_profile" --data "$src/data" --clips 02_03 --reps 1 --manifest "$out/profile.csv" >/dev/null ||
  fail "bapbench_profile"
grep -q "^toy,02_03," "$out/profile.csv" || fail "no toy row in the decode profile"
echo "toy codec: in codecs --json, the frontier, Table 2, the fuzz targets and the decode profile"
