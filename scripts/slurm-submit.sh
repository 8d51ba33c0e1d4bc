#!/usr/bin/env bash
# Submits an experiment to Slurm: a job array of SHARDS tasks
# (scripts/slurm-run.sh, one shard each, into the shared OUT_DIR) and a final
# report job that starts when every task has succeeded (afterok). Prints
# "array <id>" and "report <id>". Extra arguments go to both sbatch calls
# (partition, account, --time, --cpus-per-task, ...).
#
#   scripts/slurm-submit.sh configs/paper.yaml /shared/out/paper 32 --time=2:00:00
#
# Run from the checkout (or set THIRDEYE_BIN): the tasks find build/bin/thirdeye
# from the submit directory. OUT_DIR and the data root must be on a file system
# every node sees.
set -euo pipefail
usage="usage: slurm-submit.sh CONFIG OUT_DIR SHARDS [sbatch args...]"
config=${1:?$usage}
out=${2:?$usage}
shards=${3:?$usage}
shift 3
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "slurm-submit.sh: SHARDS must be a positive integer, not '$shards'" >&2; exit 2; }
[[ -f $config ]] || { echo "slurm-submit.sh: no config file $config" >&2; exit 2; }
script=$(dirname "$0")/slurm-run.sh
mkdir -p "$out/logs/slurm"
# Slurm's own messages (a time limit, a cancellation) go to the task's log
# too; append, since the task itself writes there.
logs=$out/logs/slurm
array=$(sbatch --parsable --array="1-$shards" --output="$logs/%A_%a.log" --open-mode=append \
  "$@" "$script" "$config" "$out" "$shards")
array=${array%%;*}  # "id;cluster" on multi-cluster installations
report=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --cpus-per-task=1 --job-name=thirdeye-report --output="$logs/%j_report.log" --open-mode=append \
  "$@" "$script" --report "$out")
report=${report%%;*}
echo "array $array"
echo "report $report"
