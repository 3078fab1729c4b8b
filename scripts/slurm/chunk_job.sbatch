#!/usr/bin/env bash
# One chunk of a `lvba chunk-plan` as a Slurm array task (task id = chunk index). Submitted by
# submit_chunks.sh; also runs by hand: SLURM_ARRAY_TASK_ID=3 bash chunk_job.sbatch PLAN [options].
#SBATCH --job-name=lvba-chunk
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=04:00:00
#SBATCH --output=lvba-chunk-%A_%a.out
set -euo pipefail
plan=$1
shift
task=${SLURM_ARRAY_TASK_ID:?"SLURM_ARRAY_TASK_ID is not set (an array task index)"}
threads=${SLURM_CPUS_PER_TASK:-$(nproc)}
lvba=${LVBA_BIN:-lvba}
id=$(printf '%03d' "$task")
dataset=$(jq -r .dataset "$plan/plan.json")
format=$(jq -r .format "$plan/plan.json")
set +e
"$lvba" run --dataset "$dataset" --format "$format" --images "$plan/chunk_$id.images" --no-keyframes --no-eval --no-trainer-outputs \
  --quiet --threads "$threads" --out "$plan/run_$id" "$@" > "$plan/run_$id.log" 2>&1
rc=$?
set -e
tail -n 3 "$plan/run_$id.log"
# A degraded chunk (exit 3) still has complete outputs: the merge reports it, so it is no failure here.
if [ $rc -eq 3 ]; then exit 0; fi
exit $rc
