#!/usr/bin/env bash
# Side by side on the same frames: the input poses, COLMAP 3.8's own known-pose refinement and
# lvba, each judged by `lvba eval` (the paper's colorize-and-render PSNR/SSIM), with wall times.
#
# Usage: scripts/compare_colmap.sh DATASET OUT [dataset options for lvba, e.g. --frames 0:20]
#
# COLMAP's pipeline: feature_extractor (the known camera, CPU SIFT) -> sequential_matcher ->
# point_triangulator from a model holding the input poses (image ids from COLMAP's database) ->
# bundle_adjuster with the intrinsics fixed. bundle_adjuster fixes its gauge by its own choice of
# images and can change the scale (it did on a forward drive of KITTI), so its result is aligned
# to the input poses by a similarity (lvba align-model) before it is judged; the table says so.
# Writes OUT/comparison.md (the table; when a method registered fewer frames than the others, a
# second table scores all on the frames all have) and keeps every intermediate in OUT/. Exit code
# 3 when a method registered fewer than half the frames (its row says FLAGGED).
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
dataset=$1 out=$2
shift 2
extra=("$@")
root=$(cd "$(dirname "$0")/.." && pwd)
lvba=${LVBA_BIN:-$root/build/lvba}
[ -x "$lvba" ] || bash "$root/scripts/setup.sh"
command -v colmap >/dev/null || { echo "compare_colmap: colmap not found (bash scripts/setup.sh installs it)"; exit 1; }
mkdir -p "$out"
source "$root/scripts/lib/eval_table.sh"

echo "== lvba run"
t0=$(now)
"$lvba" run --dataset "$dataset" "${extra[@]}" --quiet --out "$out/lvba" > "$out/lvba_run.txt"
t_lvba=$(elapsed "$t0" "$(now)")

# The frames lvba used, their image folder and the camera, from lvba's own outputs.
image_path=$(sed -n 's/^image_path=//p' "$out/lvba/project.ini")
awk '!/^#/ { if (k % 2 == 0) print $10; ++k }' "$out/lvba/sparse/0/images.txt" > "$out/image_list.txt"
read -r cam_model cam_params < <(awk '!/^#/ && NF > 4 { printf "%s ", $2; for (i = 5; i <= NF; ++i) printf "%s%s", $i, (i < NF ? "," : "\n") }' \
  "$out/lvba/sparse/0/cameras.txt")

echo "== COLMAP: features, matches, triangulation from the input poses, bundle adjustment"
rm -rf "$out/colmap" && mkdir -p "$out/colmap/triangulated" "$out/colmap/adjusted"
t0=$(now)
colmap feature_extractor --database_path "$out/colmap/database.db" --image_path "$image_path" \
  --image_list_path "$out/image_list.txt" --ImageReader.single_camera 1 \
  --ImageReader.camera_model "$cam_model" --ImageReader.camera_params "$cam_params" \
  --SiftExtraction.use_gpu 0 > "$out/colmap/log.txt" 2>&1
t1=$(now)
colmap sequential_matcher --database_path "$out/colmap/database.db" --SiftMatching.use_gpu 0 >> "$out/colmap/log.txt" 2>&1
t2=$(now)
"$lvba" model-from-poses --dataset "$dataset" "${extra[@]}" --database "$out/colmap/database.db" --out "$out/colmap/input" >> "$out/colmap/log.txt"
colmap point_triangulator --database_path "$out/colmap/database.db" --image_path "$image_path" \
  --input_path "$out/colmap/input" --output_path "$out/colmap/triangulated" >> "$out/colmap/log.txt" 2>&1
t3=$(now)
colmap bundle_adjuster --input_path "$out/colmap/triangulated" --output_path "$out/colmap/adjusted" \
  --BundleAdjustment.refine_focal_length 0 --BundleAdjustment.refine_principal_point 0 \
  --BundleAdjustment.refine_extra_params 0 >> "$out/colmap/log.txt" 2>&1
t4=$(now)
t_colmap=$(elapsed "$t0" "$t4")
t_colmap_steps="extract $(elapsed "$t0" "$t1"), match $(elapsed "$t1" "$t2"), triangulate $(elapsed "$t2" "$t3"), BA $(elapsed "$t3" "$t4")"
"$lvba" align-model --dataset "$dataset" "${extra[@]}" --model "$out/colmap/adjusted" --out "$out/colmap/aligned" >> "$out/colmap/log.txt"

echo "== lvba eval of each, on its own frames and on the frames all registered"
eval_input_and_lvba "$dataset" "$out" "${extra[@]}"
"$lvba" eval --dataset "$dataset" "${extra[@]}" --model "$out/colmap/aligned" --out "$out/eval_colmap" > /dev/null 2>&1
total=$(frames_of "$out/eval_input/report.json")
n_common=$(common_images "$out/common.images" "$out/lvba/sparse/0" "$out/colmap/aligned")
if [ "$n_common" -gt 0 ] && [ "$n_common" -lt "$total" ]; then
  eval_common "$dataset" "$out" input "${extra[@]}"
  eval_common "$dataset" "$out" lvba "${extra[@]}" --model "$out/lvba/sparse/0" --lidar-poses "$out/lvba/poses/lidar_poses.txt"
  eval_common "$dataset" "$out" colmap "${extra[@]}" --model "$out/colmap/aligned"
fi

{
  echo "Each method on the frames it registered:"
  echo
  eval_header
  eval_row "input poses" "$out/eval_input/report.json" "-" "the dataset's poses, exposures 1" "$total"
  eval_row "COLMAP 3.8 known-pose BA" "$out/eval_colmap/report.json" "$t_colmap" "$t_colmap_steps; similarity-aligned to the input poses; exposures 1" "$total"
  eval_row "lvba" "$out/eval_lvba/report.json" "$t_lvba" "LiDAR BA + visual BA, with exposures" "$total"
  if [ "$n_common" -eq "$total" ]; then
    echo
    echo "Every method registered all $total frames: the rows above are on the same frames."
  elif [ "$n_common" -gt 0 ]; then
    echo
    echo "On the $n_common frames all registered (the map coloured from those frames only):"
    echo
    eval_header
    eval_row "input poses" "$out/eval_input_common/report.json" "-" "" "$n_common"
    eval_row "COLMAP 3.8 known-pose BA" "$out/eval_colmap_common/report.json" "-" "" "$n_common"
    eval_row "lvba" "$out/eval_lvba_common/report.json" "-" "" "$n_common"
  else
    echo
    echo "No frame was registered by every method: there is no common subset to score."
  fi
} | tee "$out/comparison.md"
if any_flagged "$total" "$out/eval_colmap/report.json" "$out/eval_lvba/report.json"; then
  echo "compare_colmap: a method registered fewer than half the $total frames (flagged above)"
  exit 3
fi
