#!/usr/bin/env bash
# `bapbench totals` over frontier folders that split a corpus by codec (a codec rerun after a change)
# equals the totals of one run of all of them, on every deterministic column; a codec measured on a
# clip in two folders is refused (exit 2), or with --replace taken from the later folder; --encode-reps and --sample-poses reach machine.json.
#   totals_split.sh BAPBENCH ROOT WORKDIR
set -euo pipefail
bapbench=$1 root=$2 work=$3
data=$root/../shared/data/corpus
[ -d "$data" ] || { echo "totals_split: no corpus at $data" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
run() {  # OUT CODECS
  "$bapbench" frontier --data "$data" --clips 16_49,127_08 --no-plots --progress never --min-time 0 --min-reps 1 \
    --encode-reps 1 --sample-poses 2 --codecs "$2" -o "$work/$1" >"$work/$1.log"
}
run all mpeg4-fast:step=4,64,bounded-pack:max-error=0.01,0.1,1
run ref mpeg4-fast:step=4,64
run bp bounded-pack:max-error=0.01,0.1,1
"$bapbench" totals "$work/one" "$work/all" >/dev/null
"$bapbench" totals "$work/split" "$work/ref" "$work/bp" >/dev/null
"$bapbench" totals --replace "$work/replaced" "$work/all" "$work/bp" >"$work/replaced.log"
grep -q "replaces 2 earlier (clip, rate, codec) sets" "$work/replaced.log" || { cat "$work/replaced.log" >&2; exit 1; }
python3 - "$work" <<'PY'
import csv, json, sys
w = sys.argv[1]
timed = {"decode_cpu_ns_per_frame", "sample_ns_per_pose", "encode_s"}
def rows(d):
    with open(f"{w}/{d}/corpus.csv", newline="") as f:
        return [{k: v for k, v in r.items() if k not in timed} for r in csv.DictReader(f)]
one, split, replaced = rows("one"), rows("split"), rows("replaced")
if not one or one != split:
    sys.exit(f"totals_split: split totals differ from one run's ({len(one)} vs {len(split)} rows)")
if replaced != one:
    sys.exit("totals_split: totals --replace differ from one run's")
if not any(r["codec"] == "bounded-pack" and r["bytes_vs_mpeg4-fast_median"] for r in split):
    sys.exit("totals_split: no bounded-pack ratio to mpeg4-fast across the split folders")
m = json.load(open(f"{w}/bp/machine.json"))["options"]
if m.get("encode_reps") != 1 or m.get("sample_poses") != 2:
    sys.exit(f"totals_split: machine.json options {m}")
with open(f"{w}/bp/frontier.csv", newline="") as f:
    if {r["encode_reps"] for r in csv.DictReader(f)} != {"1"}:
        sys.exit("totals_split: frontier.csv encode_reps is not 1")
PY
set +e
msg=$("$bapbench" totals "$work/dup" "$work/all" "$work/bp" 2>&1 >/dev/null); rc=$?
set -e
[ "$rc" = 2 ] || { echo "totals_split: overlapping folders gave exit $rc, not 2: $msg" >&2; exit 1; }
grep -q "bounded-pack on clip .* is in an earlier folder too" <<<"$msg" || { echo "totals_split: message '$msg'" >&2; exit 1; }
[ ! -e "$work/dup" ] || { echo "totals_split: a refused totals left $work/dup behind" >&2; exit 1; }
echo "totals_split: ok"
