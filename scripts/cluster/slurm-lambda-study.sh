#!/usr/bin/env bash
# The walker's λ study as a Slurm job array: array task K runs shard K of N (N = the array's
# size, Slurm's SLURM_ARRAY_TASK_COUNT) and writes its part CSV to OUT, a folder every node
# sees. Submit, then merge once every task has finished:
#   jobid=$(sbatch --parsable --array=0-24 scripts/cluster/slurm-lambda-study.sh --iters 400)
#   sbatch --dependency=afterok:$jobid --wrap \
#     "target/release/walker lambda-study --merge 25 --out study-out --md study-out --iters 400"
# The study flags after the script name must be the same for the shards and the merge.
#SBATCH --job-name=walker-lambda
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=walker-lambda-%A-%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=0-(N-1)}"
: "${SLURM_ARRAY_TASK_COUNT:?run this with sbatch --array=0-(N-1)}"
WALKER=${WALKER:-target/release/walker}
OUT=${OUT:-study-out}
mkdir -p "$OUT"
exec "$WALKER" lambda-study --threads 1 \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$OUT" --md "$OUT" "$@"
