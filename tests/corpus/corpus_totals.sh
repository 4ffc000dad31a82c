#!/usr/bin/env bash
# The frontier over corpus trials in shards (scripts/corpus: GNU parallel, then bapbench merge), and
# the merged corpus.csv checked against its frontier.csv's per-trial rows by check_totals.py.
#   corpus_totals.sh BAPBENCH ROOT WORKDIR SHARDS CLIPS [frontier options]
set -euo pipefail
bapbench=$1 root=$2 work=$3 shards=$4 clips=$5
shift 5
data=$root/../shared/data/corpus
[ -d "$data" ] || { echo "corpus_totals: no corpus at $data" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
trials=$(tr ',' '\n' <<<"$clips" | grep -c .)
BAPBENCH=$bapbench "$root/scripts/corpus" -n "$shards" -j 2 --poll 3600 --clips "$clips" "$work" -- "$@" >"$work/corpus.log" 2>&1 \
  || { cat "$work/corpus.log" >&2; exit 1; }
for f in frontier.csv corpus.csv corpus.md; do
  [ -s "$work/merged/$f" ] || { echo "corpus_totals: merged/$f missing" >&2; exit 1; }
done
# Every shard's peak RSS came back from /usr/bin/time -v.
for k in $(seq "$shards"); do grep -q "Maximum resident set size" "$work/logs/time-$k.txt"; done
python3 "$root/tests/corpus/check_totals.py" "$work/merged" "$trials"
