#!/usr/bin/env bash
# The paper's ablation (Table II) on the KITTI raw sample, scored in both render modes: the input
# (OXTS) poses, the LiDAR BA alone, LVBA, LVBA without global scene points, LVBA without relative
# exposure times, and the LiDAR-BA cameras with LVBA's exposures (so that row and LVBA's differ
# only by the visual BA's camera poses). Every row is `lvba eval` on the same frames.
# Usage: bench/ablation.sh OUT [FRAMES=0:51]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: bench/ablation.sh OUT [FRAMES]}
frames=${2:-0:51}
data="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
drive="$data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync"
lvba=./build/lvba
common=(--no-keyframes --frames "$frames" --dataset "$drive")
mkdir -p "$out"
run() {  # NAME [run args]
  local name=$1; shift
  "$lvba" run --quiet "${common[@]}" --no-eval "$@" --overwrite --out "$out/$name" > /dev/null
}
run lidar_ba --skip-visual-ba
run lvba
run no_gsp --no-global-points
run no_ret --no-exposure
score() {  # LABEL MODE [eval args]
  local label=$1 mode=$2; shift 2
  "$lvba" eval "${common[@]}" --render "$mode" "$@" --overwrite --out "$out/eval" > /dev/null 2>&1
  jq -r '"\(.summary.psnr * 1000 | round / 1000) / \(.summary.ssim * 10000 | round / 10000)"' \
    "$out/eval/report.json"
}
lidar_poses=(--lidar-poses "$out/lidar_ba/poses/lidar_poses.txt")
echo "| poses | points: PSNR / SSIM | splat: PSNR / SSIM |"
echo "|---|---|---|"
row() {  # LABEL [eval args]
  local label=$1; shift
  echo "| $label | $(score "$label" points "$@") | $(score "$label" splat "$@") |"
}
row "input (OXTS)"
row "LiDAR BA" --model "$out/lidar_ba/sparse/0" "${lidar_poses[@]}"
row "LiDAR BA cameras, LVBA's exposures" --model "$out/lidar_ba/sparse/0" --exposures "$out/lvba/exposures.txt" \
  "${lidar_poses[@]}"
row "LVBA" --model "$out/lvba/sparse/0" "${lidar_poses[@]}"
row "LVBA w/o global scene points" --model "$out/no_gsp/sparse/0" "${lidar_poses[@]}"
row "LVBA w/o relative exposure (eps = 1)" --model "$out/no_ret/sparse/0" "${lidar_poses[@]}"
