#!/usr/bin/env bash
# A stwp-experiment sweep as a Slurm job array: task k of N runs --shard k/N into
# $SWEEP_OUT/shard-k; a dependent job merges the shards into $SWEEP_OUT/merged.
#
#   sbatch --array=1-16 experiments/cluster/stwp-sweep.sbatch \
#       --obstacles 5,10,20 --speeds 0.3,0.5,1.0 --episodes 30
#
# Environment: SWEEP_OUT (default out/sweep), STWP_EXPERIMENT (default
# build/bin/stwp-experiment from the submit directory). Every array task must see the same
# binary and input files (the manifests compare version, commit, build and input hashes).
# A task that is preempted or requeued resumes from its records/ (sbatch --requeue).
#SBATCH --job-name=stwp-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=stwp-sweep-%A_%a.log
set -euo pipefail
out=${SWEEP_OUT:-out/sweep}
bin=${STWP_EXPERIMENT:-build/bin/stwp-experiment}
if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
  echo "submit as a job array: sbatch --array=1-N $0 [flags]" >&2
  exit 2
fi
k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
mkdir -p "$out"
"$bin" --jobs "${SLURM_CPUS_PER_TASK:-1}" "$@" --shard "$k/$n" --out "$out/shard-$k"
# The first task queues the merge to run once every task of the array has succeeded.
if [[ $k -eq ${SLURM_ARRAY_TASK_MIN:-1} ]]; then
  shards=$(seq -f "$out/shard-%g" 1 "$n" | tr '\n' ' ')
  sbatch --dependency=afterok:"$SLURM_ARRAY_JOB_ID" --job-name=stwp-sweep-merge \
    --output="$out/merge-%j.log" --wrap="$bin merge $shards --out $out/merged"
fi
