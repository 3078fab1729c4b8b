#!/usr/bin/env bash
# The visual BA's pose gain with the other factors held: the full run (A) against the LiDAR BA
# alone (B, --skip-visual-ba), both scored by `lvba eval` with A's exposures and A's LiDAR poses,
# so the difference is the visual BA's camera poses and nothing else. Also the along-track offset
# of A's cameras from B's (the camera's z axis; median of |offset| and frame 0's offset). Both
# also scored with held-out colouring (`lvba eval --held-out`: each half of the shots rendered
# from the other half's colours), which does not reward a pose for fitting its own image.
# Usage: bench/pose_gain.sh OUT [FRAMES=0:51] [extra `lvba run` arguments for A, e.g. --config C]
set -euo pipefail
. "$(dirname "$0")/kitti_drive_args.sh"
common=(--no-keyframes --frames "$frames" --dataset "$drive")
"$lvba" run --quiet "${common[@]}" --skip-visual-ba --no-eval --overwrite --out "$out/B" > /dev/null
"$lvba" run --quiet "${common[@]}" "$@" --overwrite --out "$out/A" > /dev/null
score() {  # RUN NAME [eval flags]: RUN's cameras with A's exposures and LiDAR poses into OUT/NAME
  local run=$1 name=$2
  shift 2
  "$lvba" eval "${common[@]}" --model "$out/$run/sparse/0" --exposures "$out/A/exposures.txt" "$@" \
    --lidar-poses "$out/A/poses/lidar_poses.txt" --overwrite --out "$out/$name" > "$out/$name.log" 2>&1
}
score B B_scored
score A A_held_out --held-out
score B B_held_out --held-out
a=$(jq '.metrics.final' "$out/A/report.json")
b=$(jq '.summary' "$out/B_scored/report.json")
jq -rn --argjson a "$a" --argjson b "$b" \
  '"visual-BA cameras \($a.psnr * 1000 | round / 1000) dB / \($a.ssim * 10000 | round / 10000), LiDAR-BA cameras with the same exposures \($b.psnr * 1000 | round / 1000) dB / \($b.ssim * 10000 | round / 10000): pose part \(($a.psnr - $b.psnr) * 1000 | round / 1000) dB"'
jq -rn --argjson a "$(jq .summary "$out/A_held_out/report.json")" --argjson b "$(jq .summary "$out/B_held_out/report.json")" \
  '"held out: visual-BA cameras \($a.psnr * 1000 | round / 1000) dB, LiDAR-BA cameras \($b.psnr * 1000 | round / 1000) dB: pose part \(($a.psnr - $b.psnr) * 1000 | round / 1000) dB"'
# Along-track offsets: TUM rows "t x y z qx qy qz qw"; the camera's z axis in the world is the
# third column of R(q).
offsets=$(paste -d' ' <(grep -v '^#' "$out/A/poses/camera_poses.txt") <(grep -v '^#' "$out/B/poses/camera_poses.txt") |
  awk '{ x=$13; y=$14; z=$15; w=$16;
         zx=2*(x*z+y*w); zy=2*(y*z-x*w); zz=1-2*(x*x+y*y);
         printf "%.4f\n", 100*(($2-$10)*zx+($3-$11)*zy+($4-$12)*zz) }')
first=$(head -n 1 <<< "$offsets")
median=$(tr -d - <<< "$offsets" | sort -g | awk '{ a[NR]=$1 } END { print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2) }')
range=$(sort -g <<< "$offsets" | sed -n '1p;$p' | paste -sd' ')
echo "along-track offset of the visual-BA cameras from the LiDAR-BA cameras (cm): median |d| $median, frame 0 $first, min max $range"
