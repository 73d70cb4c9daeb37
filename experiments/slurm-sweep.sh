#!/bin/bash
# A sharded sweep as a Slurm job array: every array task computes one shard, with no
# coordination; the parts together are the unsharded sweep.
#
#   mkdir -p results/ur5e-large logs
#   jobid=$(sbatch --parsable experiments/slurm-sweep.sh)
#   sbatch --dependency=afterok:"$jobid" --wrap "urkin merge results/ur5e-large"
#
# Instead of merging, polars (or any Parquet reader) can read the parts as one dataset, e.g. in
# Python: polars.scan_parquet("results/ur5e-large/box-1cm.shard-*-of-32.*parquet").sort("sample")
# (a shard of more than 1,048,576 samples is itself written as part files).
#SBATCH --job-name=urkin-sweep
#SBATCH --array=1-32
#SBATCH --cpus-per-task=8
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=logs/urkin-sweep-%A-%a.out
set -euo pipefail

EXPERIMENT=${EXPERIMENT:-experiments/sweep-large.toml}
OUT=${OUT:-results/ur5e-large}
URKIN=${URKIN:-urkin}

mkdir -p "$OUT"
"$URKIN" sweep "$EXPERIMENT" --out "$OUT" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
    --json > "$OUT/shard-${SLURM_ARRAY_TASK_ID}.json"
