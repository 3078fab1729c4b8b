#!/usr/bin/env bash
# LiDAR BA wall time and peak memory: the 51-frame KITTI raw sample and N simulated scans.
# Usage: bench/lidar_ba.sh [N_SIMULATED=200]
set -euo pipefail
cd "$(dirname "$0")/.."
data="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
n="${1:-200}"
out=$(mktemp -d)
measure() {  # label, command...
  local label=$1; shift
  /usr/bin/time -f "%e %M" -o "$out/time" "$@" > "$out/log" 2>/dev/null
  read -r wall kb < "$out/time"
  printf "%s: wall %.1f s, peak RSS %.0f MiB, %s\n" "$label" "$wall" "$((kb / 1024))" "$(grep lidar-ba: "$out/log")"
}
measure "kitti_raw 51 scans" ./build/lvba lidar-ba --dataset "$data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync" --no-keyframes --out "$out/kitti"
./build/lvba simulate --out "$out/sim" --frames "$n" --width 64 --height 48 --lidar-drift 0.01,0.05 >/dev/null 2>&1
measure "simulated $n scans (spinning64)" ./build/lvba lidar-ba --dataset "$out/sim" --no-keyframes --out "$out/simba"
rm -rf "$out"
