#!/usr/bin/env bash
# The merge of a chunk plan's runs (after every chunk_job.sbatch task succeeded); also runs by
# hand: bash merge_job.sbatch PLAN OUT [the chunks' lvba run options; --config is used].
#SBATCH --job-name=lvba-merge
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=02:00:00
#SBATCH --output=lvba-merge-%j.out
set -euo pipefail
plan=$1 out=$2
shift 2
lvba=${LVBA_BIN:-lvba}
args=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--config" ]; then args+=(--config "$2"); shift; fi
  shift
done
set +e
"$lvba" merge-chunks --plan "$plan" --out "$out" --quiet --threads "${SLURM_CPUS_PER_TASK:-$(nproc)}" "${args[@]}"
rc=$?
set -e
if [ $rc -eq 3 ]; then echo "lvba-merge: done, but some chunk was degraded (see $out/report.json)"; exit 0; fi
exit $rc
