#!/usr/bin/env bash
# One shard of an experiment as one task of a Slurm job array, all tasks
# writing into one shared output directory (per-job files, so shards never
# collide). scripts/slurm-submit.sh submits the array and the dependent report
# job; by hand:
#
#   sbatch --array=1-32 scripts/slurm-run.sh configs/paper.yaml /shared/out/paper 32
#   sbatch --dependency=afterok:<array job id> scripts/slurm-run.sh --report /shared/out/paper
#
# Concurrent jobs (and render threads) inside a task follow the allocation:
# SLURM_CPUS_PER_TASK, else the CPUs Slurm gave this node
# (SLURM_JOB_CPUS_PER_NODE), else nproc.
# Each task's log goes to OUT/logs/slurm/<array job>_<task>.log.
#
# A task that is preempted or cancelled can simply be resubmitted
# (sbatch --array=<task> ...): finished jobs are kept and only the rest runs.
#
# The #SBATCH defaults below are for configs/paper.yaml; `thirdeye run CONFIG
# --dry-run` prints the time per task for a given array size.
#SBATCH --job-name=thirdeye
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=24:00:00
#SBATCH --output=/dev/null
set -euo pipefail
usage="usage: slurm-run.sh CONFIG OUT_DIR SHARDS | slurm-run.sh --report OUT_DIR"
# Under sbatch the script runs from a spool copy: find thirdeye from the
# submit directory unless THIRDEYE_BIN says where it is.
bin=${THIRDEYE_BIN:-${SLURM_SUBMIT_DIR:-$(dirname "$0")/..}/build/bin/thirdeye}

# Sends this task's output to its log beside the results.
log_to() {
  mkdir -p "$(dirname "$1")"
  exec >>"$1" 2>&1
  echo "== $(date -u +%FT%TZ) $(hostname) job ${SLURM_JOB_ID:-none}: $0 ${*:2}"
}

# Concurrent jobs: the CPUs of this task's allocation.
alloc_cpus() {
  if [[ -n ${SLURM_CPUS_PER_TASK:-} ]]; then
    echo "$SLURM_CPUS_PER_TASK"
  elif [[ -n ${SLURM_JOB_CPUS_PER_NODE:-} ]]; then
    echo "${SLURM_JOB_CPUS_PER_NODE%%[(,]*}"  # "4(x2),2" -> 4
  else
    nproc
  fi
}

if [[ ${1:-} == --report ]]; then
  out=${2:?$usage}
  log_to "$out/logs/slurm/${SLURM_JOB_ID:-local}_report.log" "$@"
  exec "$bin" --quiet report "$out"
fi

config=${1:?$usage}
out=${2:?$usage}
shards=${3:?$usage}
task=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=1-$shards ...}
log_to "$out/logs/slurm/${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}_${task}.log" "$@"
cpus=$(alloc_cpus)
echo "shard $task/$shards, $cpus concurrent jobs"
# --threads: the renderer of this shard's frames also stays inside the allocation.
exec "$bin" --quiet --threads "$cpus" run "$config" --out "$out" --shard "$task/$shards" \
  --jobs "$cpus" --no-report
