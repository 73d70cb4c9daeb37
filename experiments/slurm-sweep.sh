#!/bin/bash
# A sharded sweep as a Slurm job array: every array task computes one shard, with no
# coordination; the shards together are the unsharded sweep.
#
#   mkdir -p results/ur5e-large logs
#   jobid=$(sbatch --parsable experiments/slurm-sweep.sh)
#   sbatch --dependency=afterok:"$jobid" --kill-on-invalid-dep=yes \
#       --wrap "${URKIN:-urkin} merge results/ur5e-large"
#
# Array indices are the shard numbers and start at 1 (shard K of SHARDS). SHARDS defaults to
# the array's size; set it to rerun failed shards alone, with the same count as the first run:
#
#   SHARDS=32 sbatch --array=3,17 experiments/slurm-sweep.sh
#
# If a task fails, the merge job above is cancelled instead of waiting forever
# (--kill-on-invalid-dep); rerun the failed shards as shown, then submit the merge again. A
# failed task leaves no shard-K.json and no partial Parquet file.
#
# Sizing: a task holds at most two 32,768-row chunks (about 25 MB each: one being computed by
# all its threads, one being written) and about 1 MB per thread; its peak memory stays flat near
# 125 MiB whatever the sweep's size (benches/README, "Sweep"), so --mem=2G is ample. A sample
# costs about 5 us of one CPU: sweep-large.toml's 110.5 million samples are about 10 CPU-minutes
# in all, so each of 32 tasks on 8 CPUs needs seconds of computing plus writing its 280 MB of
# Parquet; fewer CPUs per task (1 to 4) pack better on a busy cluster.
#
# Instead of merging, polars (or any Parquet reader) can read the shards as one dataset, e.g. in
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
SHARDS=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run as a job array, or set SHARDS}}
SHARD=${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=1-N)}

mkdir -p "$OUT"
# The report goes to a hidden file first, so a failed task leaves no shard-K.json behind.
report="$OUT/.shard-$SHARD.json.tmp"
trap 'rm -f "$report"' EXIT
"$URKIN" sweep "$EXPERIMENT" --out "$OUT" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "$SHARD/$SHARDS" \
    --json > "$report"
mv "$report" "$OUT/shard-$SHARD.json"
