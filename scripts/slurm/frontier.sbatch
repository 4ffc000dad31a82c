#!/usr/bin/env bash
# One shard of `bapbench frontier` per array task; submit with scripts/slurm/submit --frontier, or by hand:
#   jid=$(sbatch --parsable --array=1-16 scripts/slurm/frontier.sbatch RESULTS [frontier options...])
#   sbatch --dependency=afterany:$jid scripts/slurm/merge.sbatch RESULTS 16
# Task K of N (K = 1..N, N = the array's size) writes RESULTS/shard-K-of-N/. --exclusive: a shard
# has its node to itself, so its timings are not shared with another job's.
#SBATCH --job-name=bapbench-frontier
#SBATCH --exclusive
#SBATCH --nodes=1
#SBATCH --ntasks=1
set -euo pipefail
results=${1:?usage: frontier.sbatch RESULTS [frontier options...]}
shift
: "${SLURM_ARRAY_TASK_ID:?submit as an array job: sbatch --array=1-N}"
n=${SLURM_ARRAY_TASK_COUNT:?}
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1))
# sbatch runs a copy of this script from the spool folder: the binary comes from $BAPBENCH, else
# from the tree the job was submitted from.
bapbench=${BAPBENCH:-${SLURM_SUBMIT_DIR:-.}/build/bench/bapbench}
[ -x "$bapbench" ] || { echo "frontier.sbatch: no bapbench at $bapbench (set BAPBENCH)" >&2; exit 2; }
out="$results/shard-$k-of-$n"
echo "frontier.sbatch: shard $k/$n on $(hostname) -> $out" >&2
exec "$bapbench" frontier --shard "$k/$n" --out "$out" "$@"
