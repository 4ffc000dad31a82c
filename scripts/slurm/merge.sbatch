#!/usr/bin/env bash
# The merge after the tables or frontier array (scripts/slurm/submit submits both):
#   sbatch --dependency=afterany:$jid scripts/slurm/merge.sbatch RESULTS N [merge options...]
# Joins RESULTS/shard-*-of-N into RESULTS/merged. afterany, not afterok: a failed shard leaves no
# machine.json, and merge names it, rather than the merge silently never running.
#SBATCH --job-name=bapbench-merge
#SBATCH --nodes=1
#SBATCH --ntasks=1
set -euo pipefail
results=${1:?usage: merge.sbatch RESULTS N [merge options...]}
n=${2:?usage: merge.sbatch RESULTS N [merge options...]}
shift 2
bapbench=${BAPBENCH:-${SLURM_SUBMIT_DIR:-.}/build/bench/bapbench}
[ -x "$bapbench" ] || { echo "merge.sbatch: no bapbench at $bapbench (set BAPBENCH)" >&2; exit 2; }
shards=()
for k in $(seq "$n"); do shards+=("$results/shard-$k-of-$n"); done
exec "$bapbench" merge "$results/merged" "${shards[@]}" "$@"
