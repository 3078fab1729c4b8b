#!/usr/bin/env bash
# Issue 16's robust-start check on the shared KITTI drive: `lvba run` from the dataset's cameras
# and from every camera 0.1 m / 1 deg off (`--perturb-cameras 0.1,1`, LiDAR poses untouched), then
# frame by frame how far the second run's cameras end from the first's: centre distance, rotation
# angle, and the rotation left after the two runs' common rotation (mean rotation vector in camera
# axes) is taken out. Prints each run's final PSNR and D's chi-square and whether it was held.
# Usage: bench/bad_start.sh OUT [FRAMES=0:51] [extra `lvba run` arguments for both runs]
set -euo pipefail
. "$(dirname "$0")/kitti_drive_args.sh"
common=(--no-keyframes --frames "$frames" --dataset "$drive" --quiet --overwrite)
"$lvba" run "${common[@]}" "$@" --out "$out/start" > /dev/null
"$lvba" run "${common[@]}" "$@" --perturb-cameras 0.1,1 --out "$out/bad" > /dev/null
for run in start bad; do
  jq -r --arg run "$run" '"\($run): final \(.metrics.final.psnr * 1000 | round / 1000) dB, D chi-square \(.extrinsic_correction.chi2 * 10 | round / 10) (held: \(.extrinsic_correction.held))"' "$out/$run/report.json"
done
# TUM rows "t x y z qx qy qz qw" of the two runs, paired by line: per frame the centre distance
# (cm) and the rotation vector (deg, camera axes) of q_start^-1 * q_bad.
paste -d' ' <(grep -v '^#' "$out/start/poses/camera_poses.txt") <(grep -v '^#' "$out/bad/poses/camera_poses.txt") |
  awk '{
    ax=$5; ay=$6; az=$7; aw=$8; bx=$13; by=$14; bz=$15; bw=$16;
    w = aw*bw + ax*bx + ay*by + az*bz; x = aw*bx - ax*bw - ay*bz + az*by;
    y = aw*by + ax*bz - ay*bw - az*bx; z = aw*bz - ax*by + ay*bx - az*bw;
    if (w < 0) { w = -w; x = -x; y = -y; z = -z }
    s = sqrt(x*x + y*y + z*z); k = (s > 0 ? 2 * atan2(s, w) / s : 2) * 57.29577951308232;
    printf "%d %.6f %.6f %.6f %.6f\n", NR - 1, 100 * sqrt(($2-$10)^2 + ($3-$11)^2 + ($4-$12)^2), k*x, k*y, k*z
  }' > "$out/frames.txt"
awk '{ mx += $3; my += $4; mz += $5; n++ } END { printf "%.6f %.6f %.6f\n", mx/n, my/n, mz/n }' "$out/frames.txt" > "$out/common.txt"
read -r cx cy cz < "$out/common.txt"
awk -v cx="$cx" -v cy="$cy" -v cz="$cz" '{ printf "%d %.4f %.4f %.4f\n", $1, $2, sqrt($3^2+$4^2+$5^2), sqrt(($3-cx)^2+($4-cy)^2+($5-cz)^2) }' \
  "$out/frames.txt" > "$out/differences.txt"
stats() {  # COLUMN NAME UNIT: median and max over the frames, and the frame of the max
  local m
  m=$(sort -g -k"$1" "$out/differences.txt" | awk -v c="$1" '{ v[NR] = $c; f[NR] = $1 } END { printf "median %.3f, max %.3f (frame %d)", v[int((NR + 1) / 2)], v[NR], f[NR] }')
  echo "$2: $m $3"
}
stats 2 "centre distance" cm
stats 3 "rotation" deg
stats 4 "rotation without the common part" deg
printf "common rotation (camera axes, deg): %.4f %.4f %.4f\n" "$cx" "$cy" "$cz"
