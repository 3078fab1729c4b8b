#!/usr/bin/env bash
# Reading a ROS1 bag: the shared KITTI drive written as a bag (Velodyne PointCloud2 with per-point
# `time`, raw rgb8 images, OXTS as IMU Odometry; tests/tools/write_test_bag.cc), then
#   1. the first load (one pass, unpacking into the cache): wall time and peak memory against the
#      bag's size, for all frames and for a 10-frame selection (the pass stops once it is complete);
#   2. the second load of the same selection (the cache);
#   3. `lvba run` from the bag against `lvba run` from the kitti_raw folder: wall time and PSNR.
# Usage: bench/rosbag.sh [COMPRESSION=lz4]   (needs a build with the tests: build/tests/)
set -euo pipefail
cd "$(dirname "$0")/.."
data="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
drive="$data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
bag="$out/drive.bag"
./build/tests/lvba_write_test_bag --dataset "$drive" --out "$bag" --time velodyne --pose-frame imu --image rgb8 \
  --compression "${1:-lz4}"
printf "bag: %d MiB (%s)\n" "$(( $(stat -c %s "$bag") / 1048576 ))" "${1:-lz4}"
measure() {  # label, then lvba arguments
  local label=$1; shift
  /usr/bin/time -f "%e %M" -o "$out/time" ./build/lvba "$@" > "$out/log" 2>&1
  read -r wall kb < "$out/time"
  printf "%s: wall %.2f s, peak RSS %d MiB\n" "$label" "$wall" "$((kb / 1024))"
}
rig=(--rig "$bag.rig.yaml" --no-keyframes)
measure "load all 51 frames (first)" inspect --dataset "$bag" "${rig[@]}" --bag-cache "$out/cache_all"
measure "load all 51 frames (cached)" inspect --dataset "$bag" "${rig[@]}" --bag-cache "$out/cache_all"
measure "load frames 0:10 (first)" inspect --dataset "$bag" "${rig[@]}" --frames 0:10 --bag-cache "$out/cache_10"
measure "run from the bag" run --quiet --dataset "$bag" "${rig[@]}" --bag-cache "$out/cache_all" --out "$out/run_bag"
measure "run from kitti_raw" run --quiet --dataset "$drive" --no-keyframes --out "$out/run_kitti"
for r in run_bag run_kitti; do
  jq -r --arg r "$r" '"\($r): final PSNR \(.metrics.final.psnr * 100 | round / 100) dB, SSIM \(.metrics.final.ssim * 1000 | round / 1000)"' "$out/$r/report.json"
done
