#!/usr/bin/env bash
# A long recording on a Slurm cluster: plans the chunks, submits one array task per chunk
# (chunk_job.sbatch) and the merge as a job that starts when every task succeeded
# (merge_job.sbatch, --dependency=afterok). Run it on a login node from the repository; the
# dataset, the lvba binary and OUT must be on a file system the compute nodes share.
#
# Usage: scripts/slurm/submit_chunks.sh DATASET OUT CHUNK OVERLAP [lvba run options for every chunk]
#   sbatch options (partition, account, time, memory) go in SBATCH_* environment variables or
#   the #SBATCH lines of the two job scripts.
set -euo pipefail
if [ $# -lt 4 ]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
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
array=$(sbatch --parsable --array=0-$((n - 1)) "$here/chunk_job.sbatch" "$plan" "$@")
merge=$(sbatch --parsable --dependency=afterok:"$array" "$here/merge_job.sbatch" "$plan" "$(realpath -m "$out/merged")" "$@")
echo "submitted: chunks array $array ($n tasks), merge $merge -> $out/merged"
