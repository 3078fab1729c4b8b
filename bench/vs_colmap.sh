#!/usr/bin/env bash
# lvba against COLMAP 3.8's known-pose refinement on the same frames, in one run on this machine
# (scripts/compare_colmap.sh does the work): wall-time ratio and PSNR/SSIM difference.
# Usage: bench/vs_colmap.sh OUT [DATASET] [dataset options]   (default: KITTI raw 0009, all 51 frames)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: bench/vs_colmap.sh OUT [DATASET] [dataset options]}
data="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
dataset=${2:-$data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync}
shift $(( $# >= 2 ? 2 : 1 ))
extra=("$@")
[ ${#extra[@]} -gt 0 ] || extra=(--frames 0:51 --no-keyframes)
bash scripts/compare_colmap.sh "$dataset" "$out" "${extra[@]}" > "$out.log" 2>&1 || { tail "$out.log"; exit 1; }
cat "$out/comparison.md"
awk -F'|' '
  /COLMAP 3.8/ { cp = $3; cs = $4; ct = $7 }
  /^\| lvba / { lp = $3; ls = $4; lt = $7 }
  END { printf "time lvba / COLMAP: %.2f (%.1f s / %.1f s); PSNR lvba - COLMAP: %+.2f dB; SSIM lvba - COLMAP: %+.4f\n",
        lt / ct, lt, ct, lp - cp, ls - cs }' "$out/comparison.md"
