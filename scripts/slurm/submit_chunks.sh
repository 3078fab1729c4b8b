#!/usr/bin/env bash
# A long recording on a Slurm cluster: plans the chunks, submits one array task per chunk
# (chunk_job.sbatch), one array per level of the hierarchical LiDAR BA (hierarchy_job.sbatch,
# each after the one below) and the merge as a job that starts when every task succeeded
# (merge_job.sbatch, --dependency=afterok). Run it on a login node from the repository; the
# dataset, the lvba binary and OUT must be on a file system the compute nodes share.
#
# Usage: scripts/slurm/submit_chunks.sh DATASET OUT CHUNK OVERLAP [lvba run options for every chunk]
#   sbatch options for every job go in LVBA_SBATCH_ARGS (e.g. "--partition=batch --account=lab
#   --cpus-per-task=8 --mem=32G"; they override the #SBATCH lines of the job scripts), or in
#   sbatch's own SBATCH_* environment variables (SBATCH_PARTITION, SBATCH_ACCOUNT, ...).
set -euo pipefail
if [ $# -lt 4 ]; then
  sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
dataset=$1 out=$2 chunk=$3 overlap=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
lvba=${LVBA_BIN:-$here/../../build/lvba}
plan=$(realpath -m "$out/plan")
"$lvba" chunk-plan --dataset "$dataset" --chunk "$chunk" --overlap "$overlap" --out "$plan"
n=$(jq '.chunks | length' "$plan/plan.json")
export LVBA_BIN=$(realpath "$lvba")
read -r -a sbatch_args <<< "${LVBA_SBATCH_ARGS:-}"
array=$(sbatch --parsable "${sbatch_args[@]}" --array=0-$((n - 1)) "$here/chunk_job.sbatch" "$plan" "$@")
# The hierarchical LiDAR BA: one array per level, each after the one below (the node counts
# come from the plan and the options, so they are known now).
dataset=$(jq -r .dataset "$plan/plan.json")
after=$array
level=0
for nodes in $("$lvba" hierarchy-node --levels --plan "$plan" --dataset "$dataset" "$@"); do
  level=$((level + 1))
  after=$(sbatch --parsable "${sbatch_args[@]}" --dependency=afterok:"$after" --array=0-$((nodes - 1)) \
    "$here/hierarchy_job.sbatch" "$plan" "$level" "$@")
done
merge=$(sbatch --parsable "${sbatch_args[@]}" --dependency=afterok:"$after" "$here/merge_job.sbatch" "$plan" \
  "$(realpath -m "$out/merged")" "$@")
echo "submitted: chunks array $array ($n tasks), $level hierarchy level(s), merge $merge -> $out/merged"
