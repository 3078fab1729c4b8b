#!/usr/bin/env bash
# A camera rig against one camera on the shared KITTI drive: `lvba run --cameras 2,3` (102
# images, the colour pair) and `lvba run` (camera 2 alone), all shots. Prints each run's wall time
# and peak memory, each camera's final PSNR / SSIM in the rig run against the one-camera run's,
# and the rig's stereo baseline (centre distance of each shot's pair: mean, min, max).
# Usage: bench/rig.sh OUT [FRAMES=0:51] [extra `lvba run` arguments for the rig run]
set -euo pipefail
. "$(dirname "$0")/kitti_drive_args.sh"
common=(--no-keyframes --frames "$frames" --dataset "$drive" --quiet --overwrite)
run() {  # NAME ARGS...: wall seconds and peak RSS (MiB) into OUT/NAME.time
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o "$out/$name.time" "$lvba" run "${common[@]}" "$@" --out "$out/$name" > /dev/null
}
run one
run rig --cameras 2,3 "$@"
read -r t1 m1 < "$out/one.time"
read -r t2 m2 < "$out/rig.time"
echo "one camera: ${t1} s, $((m1 / 1024)) MiB; rig: ${t2} s, $((m2 / 1024)) MiB ($(awk -v a="$t2" -v b="$t1" 'BEGIN{printf "%.2f", a/b}')x)"
jq -r '.metrics.final.psnr as $p | .metrics.final.ssim as $s | "one camera: camera 2 \($p * 1000 | round / 1000) dB / \($s * 10000 | round / 10000)"' "$out/one/report.json"
jq -r '.metrics.final.cameras[] | "rig: \(.name) \(.psnr * 1000 | round / 1000) dB / \(.ssim * 10000 | round / 10000) (\(.n_images) images)"' "$out/rig/report.json"
# Baseline: TUM rows "t x y z ..." of the two cameras' files, paired by line.
paste -d' ' <(grep -v '^#' "$out/rig/poses/camera_poses.txt") <(grep -v '^#' "$out/rig/poses/camera_poses_image_03.txt") |
  awk '{ d = sqrt(($2-$10)^2 + ($3-$11)^2 + ($4-$12)^2); s += d; n++; if (n == 1 || d < lo) lo = d; if (d > hi) hi = d }
       END { printf "baseline (m): mean %.4f, min %.4f, max %.4f, spread %.1f mm\n", s / n, lo, hi, 1000 * (hi - lo) }'
