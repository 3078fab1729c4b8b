# Shared by the comparison scripts: markdown rows from `lvba eval` report.json files, the rule for
# peers that registered too few frames, and scoring on the frames every method has.
#
# A method that registered fewer than half the frames is flagged in its row and makes the script
# exit 3: its PSNR over two frames is no comparison with another's over fifty.

# eval_row NAME REPORT TIME NOTE TOTAL_FRAMES
eval_row() {
  jq -r --arg n "$1" --arg t "$3" --arg note "$4" --argjson total "$5" \
    '.summary as $s | (if $s.n_images * 2 < $total then "FLAGGED: registered fewer than half the frames, not comparable; " else "" end) as $flag
     | "| \($n) | \($s.psnr * 1000 | round / 1000) | \($s.ssim * 10000 | round / 10000) | \($s.coverage * 1000 | round / 1000) | \($s.n_images) / \($total) | \($t) | \($flag)\($note) |"' "$2"
}
eval_header() {
  echo "| method | PSNR (dB) | SSIM | coverage | registered / frames | time (s) | note |"
  echo "|---|---|---|---|---|---|---|"
}
# frames_of REPORT: how many images an `lvba eval` scored.
frames_of() { jq -r .summary.n_images "$1"; }
# any_flagged TOTAL_FRAMES REPORT...: true when one of the reports registered fewer than half.
any_flagged() {
  local total=$1 report
  shift
  for report in "$@"; do
    [ $(( $(frames_of "$report") * 2 )) -lt "$total" ] && return 0
  done
  return 1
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
# eval_common DATASET OUT NAME EVAL_ARGS...: `lvba eval` on the frames in OUT/common.images into
# OUT/eval_NAME_common (EVAL_ARGS: the dataset options, then the method's --model etc.).
eval_common() {
  local dataset=$1 out=$2 name=$3
  shift 3
  "$lvba" eval --dataset "$dataset" --images "$out/common.images" "$@" --out "$out/eval_${name}_common" > /dev/null 2>&1
}
# model_image_names MODEL: the image names of a COLMAP model (.bin or .txt), sorted. In images.txt
# every image takes two lines (the second, its 2D points, may be empty).
model_image_names() {
  local tmp
  tmp=$(mktemp -d)
  "$lvba" convert-model --input "$1" --output "$tmp" --output-type TXT > /dev/null
  awk '/^#/ { next } { if (k % 2 == 0) print $10; ++k }' "$tmp/images.txt" | sort
  rm -rf "$tmp"
}
# common_images FILE MODEL...: the image names all the models hold, into FILE; prints their count.
common_images() {
  local file=$1 model
  shift
  model_image_names "$1" > "$file"
  shift
  for model in "$@"; do
    model_image_names "$model" | comm -12 "$file" - > "$file.next"
    mv "$file.next" "$file"
  done
  wc -l < "$file" | tr -d ' '
}
