#!/usr/bin/env bash
# A Slurm job array for a long experiment: one shard per array task, all
# writing into one shared output directory (per-job files, so shards never
# collide), then a final report.
#
#   sbatch --array=1-32 scripts/slurm-run.sh configs/paper.yaml /shared/out/paper 32
#   # when all tasks are done (or with --dependency=afterok:<jobid>):
#   build/bin/thirdeye report /shared/out/paper
#
# A task that is preempted or killed can simply be resubmitted: finished jobs
# are kept and only the rest runs.
#SBATCH --job-name=thirdeye
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=24:00:00
#SBATCH --output=thirdeye-%A_%a.log
set -euo pipefail
config=${1:?usage: slurm-run.sh CONFIG OUT_DIR SHARDS}
out=${2:?usage: slurm-run.sh CONFIG OUT_DIR SHARDS}
shards=${3:?usage: slurm-run.sh CONFIG OUT_DIR SHARDS}
task=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=1-$shards ...}
bin=${THIRDEYE_BIN:-$(dirname "$0")/../build/bin/thirdeye}
exec "$bin" --quiet run "$config" --out "$out" --shard "$task/$shards" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --no-report
