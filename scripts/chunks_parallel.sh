#!/usr/bin/env bash
# A long recording on one machine with GNU parallel: plan the chunks, run each as its own
# `lvba run --images` job (JOBS at a time, the cores shared out among them), then the hierarchical
# LiDAR BA's nodes level by level (`lvba hierarchy-node`), merge. The same as
# `lvba run --chunk N --overlap M --jobs JOBS`, with the jobs handed to parallel (which can also
# spread them over machines with --sshlogin; the plan and dataset paths must then be shared).
#
# Usage: scripts/chunks_parallel.sh DATASET OUT CHUNK OVERLAP JOBS [lvba run options for every chunk]
#   e.g. scripts/chunks_parallel.sh ../shared/data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync \
#        /tmp/k 20 5 2 --config examples/kitti_raw/config.yaml
# Writes OUT/plan/ (chunk lists, run_NNN/ and run_NNN.log per chunk, hierarchy/) and OUT/merged/ (the outputs
# of one run). Exit code: that of lvba merge-chunks (3 when a chunk was degraded), 1 when a chunk
# failed.
set -euo pipefail
if [ $# -lt 5 ]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
dataset=$1 out=$2 chunk=$3 overlap=$4 jobs=$5
shift 5
root=$(cd "$(dirname "$0")/.." && pwd)
lvba=${LVBA_BIN:-$root/build/lvba}
[ -x "$lvba" ] || bash "$root/scripts/setup.sh"
command -v parallel >/dev/null || { echo "chunks_parallel: GNU parallel is missing (apt-get install parallel)"; exit 2; }
cores=$(nproc 2>/dev/null || echo 2)
threads=$(( cores / jobs > 0 ? cores / jobs : 1 ))
config_args=()
dataset_args=()  # a bag's --rig and topics: the plan and the merge load the dataset too
for ((i = 1; i <= $#; i++)); do
  next=$((i + 1))
  case "${!i}" in
    --config) config_args+=(--config "$(realpath "${!next}")") ;;
    --rig | --bag-cache) dataset_args+=("${!i}" "$(realpath "${!next}")") ;;
    --lidar-topic | --image-topic | --pose-topic | --initial-poses) dataset_args+=("${!i}" "${!next}") ;;
  esac
done

plan=$out/plan
"$lvba" chunk-plan --dataset "$dataset" --chunk "$chunk" --overlap "$overlap" --out "$plan" "${dataset_args[@]}"
format=$(jq -r .format "$plan/plan.json")
abs_dataset=$(jq -r .dataset "$plan/plan.json")
# {} is a chunk list, {/.} its name without .images: chunk_NNN -> run_NNN beside it.
ls "$plan"/chunk_*.images | parallel --jobs "$jobs" --halt now,fail=1 \
  "b={/.}; run=\"$plan/run_\${b#chunk_}\"; \"$lvba\" run --dataset \"$abs_dataset\" --format $format --images {} \
     --no-keyframes --no-eval --no-trainer-outputs --quiet --threads $threads --out \"\$run\" $* > \"\$run.log\" 2>&1; rc=\$?; \
     [ \$rc -eq 0 ] || [ \$rc -eq 3 ] || { tail -n 3 \"\$run.log\"; exit 1; }" \
  || { echo "chunks_parallel: a chunk failed (logs in $plan/run_*.log)"; exit 1; }
# The hierarchical LiDAR BA, level by level: each level's nodes as jobs, the dataset and options the
# chunks' own (merge-chunks would run any node left, but on its own thread count).
level=0
for nodes in $("$lvba" hierarchy-node --levels --plan "$plan" --dataset "$abs_dataset" "$@"); do
  level=$((level + 1))
  mkdir -p "$plan/hierarchy"
  seq 0 $((nodes - 1)) | parallel --jobs "$jobs" --halt now,fail=1 \
    "log=\"$plan/hierarchy/level_${level}_node_\$(printf %03d {}).log\"; \"$lvba\" hierarchy-node --level $level --node {} \
       --plan \"$plan\" --dataset \"$abs_dataset\" --format $format --images \"$plan/all.images\" --no-keyframes \
       --quiet --threads $threads $* > \"\$log\" 2>&1 || { tail -n 3 \"\$log\"; exit 1; }" \
    || { echo "chunks_parallel: a hierarchy node of level $level failed (logs in $plan/hierarchy/)"; exit 1; }
done
"$lvba" merge-chunks --plan "$plan" --out "$out/merged" --quiet "${config_args[@]}" "${dataset_args[@]}"
