#!/usr/bin/env bash
# `lvba run` end to end: wall time, peak memory, per-stage times and metrics from report.json.
# Usage: bench/run_pipeline.sh demo | kitti [FRAMES=0:51]
set -euo pipefail
cd "$(dirname "$0")/.."
data="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
out=$(mktemp -d)
case "${1:-demo}" in
  demo) /usr/bin/time -f "%e %M" -o "$out/time" ./build/lvba demo --quiet --out "$out/demo" > "$out/log"
        report="$out/demo/run/report.json" ;;
  kitti) /usr/bin/time -f "%e %M" -o "$out/time" ./build/lvba run --quiet --no-keyframes --frames "${2:-0:51}" \
           --dataset "$data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync" --out "$out/kitti" > "$out/log"
         report="$out/kitti/report.json" ;;
  *) echo "usage: bench/run_pipeline.sh demo | kitti [FRAMES]"; exit 2 ;;
esac
read -r wall kb < "$out/time"
printf "%s: wall %.1f s, peak RSS %.0f MiB\n" "$1" "$wall" "$((kb / 1024))"
jq -r '"stages: " + ([.timings_s | to_entries[] | "\(.key) \(.value * 10 | round / 10) s"] | join(", ")),
       "metrics PSNR/SSIM: " + ([.metrics | to_entries[] | select(.value != null) | "\(.key) \(.value.psnr * 100 | round / 100)/\(.value.ssim * 1000 | round / 1000)"] | join(", ")),
       "counts: \(.counts.scene_points) scene points (\(.counts.global_scene_points) global), \(.counts.residual_blocks) residual blocks, \(.counts.visual_lm_iterations) visual LM iterations, \(.flagged_frames | length) frames kept at input"' "$report"
rm -rf "$out"
