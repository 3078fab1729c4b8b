# Shared by the comparison scripts: one markdown row from an `lvba eval` report.json.
# eval_row NAME REPORT TIME NOTE
eval_row() {
  jq -r --arg n "$1" --arg t "$3" --arg note "$4" \
    '"| \($n) | \(.summary.psnr * 1000 | round / 1000) | \(.summary.ssim * 10000 | round / 10000) | \(.summary.coverage * 1000 | round / 1000) | \(.summary.n_images) | \($t) | \($note) |"' "$2"
}
eval_header() {
  echo "| method | PSNR (dB) | SSIM | coverage | images | time (s) | note |"
  echo "|---|---|---|---|---|---|---|"
}
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
# eval_input_and_lvba DATASET OUT EXTRA...: `lvba eval` of the input poses and of lvba's result
# (its model, exposures and LiDAR poses) into OUT/eval_input and OUT/eval_lvba.
eval_input_and_lvba() {
  local dataset=$1 out=$2
  shift 2
  "$lvba" eval --dataset "$dataset" "$@" --out "$out/eval_input" > /dev/null 2>&1
  "$lvba" eval --dataset "$dataset" "$@" --model "$out/lvba/sparse/0" --lidar-poses "$out/lvba/poses/lidar_poses.txt" \
    --out "$out/eval_lvba" > /dev/null 2>&1
}
