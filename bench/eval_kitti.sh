#!/usr/bin/env bash
# Wall time of `lvba eval` on the 51-frame KITTI raw sample with its OXTS poses (three runs).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
out=$(mktemp -d)
for run in 1 2 3; do
  start=$(date +%s.%N)
  ./build/lvba eval --dataset "$data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync" --no-keyframes --out "$out" 2>/dev/null | head -1
  end=$(date +%s.%N)
  printf "eval kitti_raw 51 frames run=%s wall=%.2f s\n" "$run" "$(echo "$end - $start" | bc)"
done
rm -rf "$out"
