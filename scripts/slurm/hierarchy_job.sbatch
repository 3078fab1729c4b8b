#!/usr/bin/env bash
# One node of one level of the hierarchical LiDAR BA over a chunk plan's runs, as a Slurm array
# task (task id = node index), after every chunk task and the level below. Submitted by
# submit_chunks.sh; also runs by hand: SLURM_ARRAY_TASK_ID=0 bash hierarchy_job.sbatch PLAN LEVEL [options].
#SBATCH --job-name=lvba-hierarchy
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=02:00:00
#SBATCH --output=lvba-hierarchy-%A_%a.out
set -euo pipefail
plan=$1 level=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?"SLURM_ARRAY_TASK_ID is not set (an array task index)"}
threads=${SLURM_CPUS_PER_TASK:-$(nproc)}
lvba=${LVBA_BIN:-lvba}
dataset=$(jq -r .dataset "$plan/plan.json")
format=$(jq -r .format "$plan/plan.json")
mkdir -p "$plan/hierarchy"
log=$plan/hierarchy/level_${level}_node_$(printf '%03d' "$task").log
set +e
"$lvba" hierarchy-node --plan "$plan" --level "$level" --node "$task" --dataset "$dataset" --format "$format" \
  --images "$plan/all.images" --no-keyframes --quiet --threads "$threads" "$@" > "$log" 2>&1
rc=$?
set -e
tail -n 3 "$log"
exit $rc
