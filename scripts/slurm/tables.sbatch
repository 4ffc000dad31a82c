#!/usr/bin/env bash
# One shard of `bapbench tables` per array task; submit with scripts/slurm/submit, or by hand:
#   jid=$(sbatch --parsable --array=1-16 scripts/slurm/tables.sbatch RESULTS [tables options...])
#   sbatch --dependency=afterany:$jid scripts/slurm/merge.sbatch RESULTS 16
# Task K of N (K = 1..N, N = the array's size) writes RESULTS/shard-K-of-N/. --exclusive: a shard
# has its node to itself, so its timings are not shared with another job's.
#SBATCH --job-name=bapbench-tables
#SBATCH --exclusive
#SBATCH --nodes=1
#SBATCH --ntasks=1
set -euo pipefail
results=${1:?usage: tables.sbatch RESULTS [tables options...]}
shift
: "${SLURM_ARRAY_TASK_ID:?submit as an array job: sbatch --array=1-N}"
n=${SLURM_ARRAY_TASK_COUNT:?}
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1))
# sbatch runs a copy of this script from the spool folder: the binary comes from $BAPBENCH, else
# from the tree the job was submitted from.
bapbench=${BAPBENCH:-${SLURM_SUBMIT_DIR:-.}/build/bench/bapbench}
[ -x "$bapbench" ] || { echo "tables.sbatch: no bapbench at $bapbench (set BAPBENCH)" >&2; exit 2; }
out="$results/shard-$k-of-$n"
echo "tables.sbatch: shard $k/$n on $(hostname) -> $out" >&2
exec "$bapbench" tables --shard "$k/$n" --out "$out" "$@"
