#!/usr/bin/env bash
# Side by side on the same frames: the input poses, Colmap-PCD (images registered against our
# LiDAR map) and lvba, each judged by `lvba eval`, with wall times.
#
# Usage: COLMAP_PCD_BIN=/path/to/colmap-pcd/build/src/exe/colmap \
#          scripts/compare_colmap_pcd.sh DATASET OUT [dataset options for lvba]
#
# Colmap-PCD is a COLMAP 3.8 fork (https://github.com/XiaoBaiiiiii/colmap-pcd); it is never part
# of this repository: build it yourself and point COLMAP_PCD_BIN at its `colmap` binary. Without
# the variable this script says so and stops. Its pipeline: lvba export-colmap-pcd (map.ply,
# OPENCV camera, init pose) -> feature_extractor (CPU) -> sequential_matcher -> mapper with the
# LiDAR constraints and the first image's init pose (with defaults it failed to initialise on
# KITTI) -> lvba import-colmap-pcd -> lvba eval, of each method on its own frames and of all on
# the frames every method registered. Writes OUT/comparison.md. Exit code 3 when a method
# registered fewer than half the frames (its row says FLAGGED).
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
if [ -z "${COLMAP_PCD_BIN:-}" ]; then
  echo "compare_colmap_pcd: COLMAP_PCD_BIN is not set."
  echo "  Build Colmap-PCD (https://github.com/XiaoBaiiiiii/colmap-pcd) and set COLMAP_PCD_BIN to its colmap binary."
  exit 0
fi
[ -x "$COLMAP_PCD_BIN" ] || { echo "compare_colmap_pcd: $COLMAP_PCD_BIN is not executable"; exit 1; }
dataset=$1 out=$2
shift 2
extra=("$@")
root=$(cd "$(dirname "$0")/.." && pwd)
lvba=${LVBA_BIN:-$root/build/lvba}
[ -x "$lvba" ] || bash "$root/scripts/setup.sh"
mkdir -p "$out"
source "$root/scripts/lib/eval_table.sh"

echo "== lvba run"
t0=$(now)
"$lvba" run --dataset "$dataset" "${extra[@]}" --quiet --out "$out/lvba" > "$out/lvba_run.txt"
t_lvba=$(elapsed "$t0" "$(now)")

echo "== Colmap-PCD"
rm -rf "$out/pcd" && mkdir -p "$out/pcd/sparse"
# The map from lvba's refined LiDAR poses, so both methods stand on the same map.
"$lvba" export-colmap-pcd --dataset "$dataset" "${extra[@]}" --lidar-poses "$out/lvba/poses/lidar_poses.txt" \
  --out "$out/pcd/input" > "$out/pcd/log.txt"
read -r _ _ _ fx fy cx cy _ < "$out/pcd/input/camera.txt"
mapfile -t init < <(tr ' ' '\n' < "$out/pcd/input/mapper_options.txt")
t0=$(now)
"$COLMAP_PCD_BIN" feature_extractor --database_path "$out/pcd/database.db" --image_path "$out/pcd/input/images" \
  --ImageReader.single_camera 1 --ImageReader.camera_model OPENCV \
  --ImageReader.camera_params "$fx,$fy,$cx,$cy,0,0,0,0" --SiftExtraction.use_gpu 0 >> "$out/pcd/log.txt" 2>&1
t1=$(now)
"$COLMAP_PCD_BIN" sequential_matcher --database_path "$out/pcd/database.db" --SiftMatching.use_gpu 0 >> "$out/pcd/log.txt" 2>&1
t2=$(now)
"$COLMAP_PCD_BIN" mapper --database_path "$out/pcd/database.db" --image_path "$out/pcd/input/images" \
  --output_path "$out/pcd/sparse" --Mapper.lidar_pointcloud_path "$out/pcd/input/map.ply" \
  --Mapper.if_add_lidar_constraint 1 --Mapper.if_add_lidar_corresponding 1 "${init[@]}" >> "$out/pcd/log.txt" 2>&1
t3=$(now)
t_pcd=$(elapsed "$t0" "$t3")
t_pcd_steps="extract $(elapsed "$t0" "$t1"), match $(elapsed "$t1" "$t2"), mapper $(elapsed "$t2" "$t3")"
[ -d "$out/pcd/sparse/0" ] || { echo "compare_colmap_pcd: Colmap-PCD produced no model (see $out/pcd/log.txt)"; exit 1; }
"$lvba" import-colmap-pcd --dataset "$dataset" "${extra[@]}" --model "$out/pcd/sparse/0" --out "$out/pcd/ours" >> "$out/pcd/log.txt"

echo "== lvba eval of each, on its own frames and on the frames both registered"
eval_input_and_lvba "$dataset" "$out" "${extra[@]}"
pcd_eval=(--model "$out/pcd/ours" --lidar-poses "$out/lvba/poses/lidar_poses.txt")
"$lvba" eval --dataset "$dataset" "${extra[@]}" "${pcd_eval[@]}" --out "$out/eval_pcd" > /dev/null 2>&1
total=$(frames_of "$out/eval_input/report.json")
n_common=$(common_images "$out/common.images" "$out/lvba/sparse/0" "$out/pcd/ours")
if [ "$n_common" -gt 0 ] && [ "$n_common" -lt "$total" ]; then
  eval_common "$dataset" "$out" input "${extra[@]}"
  eval_common "$dataset" "$out" lvba "${extra[@]}" --model "$out/lvba/sparse/0" --lidar-poses "$out/lvba/poses/lidar_poses.txt"
  eval_common "$dataset" "$out" pcd "${extra[@]}" "${pcd_eval[@]}"
fi

{
  echo "Each method on the frames it registered:"
  echo
  eval_header
  eval_row "input poses" "$out/eval_input/report.json" "-" "the dataset's poses, exposures 1" "$total"
  eval_row "Colmap-PCD" "$out/eval_pcd/report.json" "$t_pcd" "$t_pcd_steps; on lvba's LiDAR map; exposures 1" "$total"
  eval_row "lvba" "$out/eval_lvba/report.json" "$t_lvba" "LiDAR BA + visual BA, with exposures" "$total"
  echo
  if [ "$n_common" -eq "$total" ]; then
    echo "Both registered all $total frames: the rows above are on the same frames."
  elif [ "$n_common" -gt 0 ]; then
    echo "On the $n_common frames both registered (the map coloured from those frames only):"
    echo
    eval_header
    eval_row "input poses" "$out/eval_input_common/report.json" "-" "" "$n_common"
    eval_row "Colmap-PCD" "$out/eval_pcd_common/report.json" "-" "" "$n_common"
    eval_row "lvba" "$out/eval_lvba_common/report.json" "-" "" "$n_common"
  else
    echo "No frame was registered by both methods: there is no common subset to score."
  fi
} | tee "$out/comparison.md"
if any_flagged "$total" "$out/eval_pcd/report.json" "$out/eval_lvba/report.json"; then
  echo "compare_colmap_pcd: a method registered fewer than half the $total frames (flagged above)"
  exit 3
fi
