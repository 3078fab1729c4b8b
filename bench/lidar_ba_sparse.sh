#!/usr/bin/env bash
# LiDAR BA wall time and peak memory against the drive's length, dense and sparse normal
# equations (lidar/scan_normal_equations.h): simulated streets of N scans (spinning32, 64x48
# images: only the scans matter), `lvba lidar-ba` with --dense-max-scans 0 (always sparse) and,
# up to DENSE_UP_TO scans, with the dense solve. The drift per frame (DRIFT, m,deg) defaults to
# 2 mm / 0.01 deg, so that the accumulated error stays within what one BA's voxels associate at
# every length (1 cm / 0.05 deg per frame is 1 deg after 400 frames: a chunk's job) and the
# figures compare the solver, not the problem.
# Usage: bench/lidar_ba_sparse.sh [N...]   (default 100 200 400 800 1600; DENSE_UP_TO=400)
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100 200 400 800 1600)
dense_up_to=${DENSE_UP_TO:-400}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
measure() {  # label, command...
  local label=$1; shift
  /usr/bin/time -f "%e %M" -o "$out/time" "$@" > "$out/log" 2>/dev/null
  read -r wall kb < "$out/time"
  printf "%s: wall %.1f s (%.3f s/scan), peak RSS %d MiB, LM steps %s, %s\n" "$label" "$wall" \
    "$(echo "$wall / $n" | bc -l)" "$((kb / 1024))" "$(jq .lidar_ba.lm_iterations "$out/ba/report.json")" \
    "$(grep lidar-ba: "$out/log" | sed 's/ plane points -> .*/ plane points/')"
}
for n in "${sizes[@]}"; do
  ./build/lvba simulate --out "$out/sim" --frames "$n" --width 64 --height 48 --lidar spinning32 \
    --lidar-drift "${DRIFT:-0.002,0.01}" --overwrite > /dev/null 2>&1
  measure "$n scans, sparse" ./build/lvba lidar-ba --dataset "$out/sim" --no-keyframes --dense-max-scans 0 --out "$out/ba"
  if [ "$n" -le "$dense_up_to" ]; then
    measure "$n scans, dense " ./build/lvba lidar-ba --dataset "$out/sim" --no-keyframes --dense-max-scans 1000000 \
      --out "$out/ba" --overwrite
  fi
  rm -rf "$out/ba"
done
