#!/usr/bin/env bash
#SBATCH --job-name=slambot-mc
#SBATCH --cpus-per-task=1
#SBATCH --requeue
# One shard of a slambot Monte Carlo batch per task of a Slurm job array: task i of n runs the
# runs r with r % n == i into OUT/shards/shard_<i>. A requeued or re-submitted task resumes
# its shard (mc --resume). Submit the whole batch and its merge with tools/workflow/slurm/submit,
# or by hand:
#   sbatch --array=0-9 tools/workflow/slurm/mc_shard.sbatch SLAMBOT SCENARIO RUNS 10 OUT [mc options]
# n is an argument, not SLURM_ARRAY_TASK_COUNT, so that re-submitting one task
# (--array=3) keeps the batch's shard arithmetic.
set -euo pipefail
if [[ $# -lt 5 ]]; then
  echo "mc_shard.sbatch: expected SLAMBOT SCENARIO RUNS SHARDS OUT [mc options], got $# arguments" >&2
  exit 2
fi
slambot=$1 scenario=$2 runs=$3 shards=$4 out=$5
shift 5
if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  echo "mc_shard.sbatch: SLURM_ARRAY_TASK_ID is not set: submit it as an array job (sbatch --array=0-$((shards - 1)))" >&2
  exit 2
fi
exec "$slambot" mc "$scenario" --runs "$runs" --shard "$SLURM_ARRAY_TASK_ID/$shards" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --out "$out/shards/shard_$SLURM_ARRAY_TASK_ID" "$@"
