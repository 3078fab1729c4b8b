#!/usr/bin/env bash
# Runs `lvba run` on many datasets (or one dataset with many configs), one output folder each, and
# collects every report.json into one table in the paper's Table I layout (sequence x method x
# PSNR/SSIM). A failing run is reported and the batch goes on.
#
# Usage: scripts/batch_run.sh LIST.txt OUT_ROOT
# LIST.txt: one run per line, "NAME DATASET [CONFIG.yaml|-] [more lvba run options...]";
#           '#' starts a comment. Example:
#   kitti_0009   ../shared/data/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync  examples/kitti_raw/config.yaml --frames 0:20
#   street_gsp0  /tmp/sim  -  --no-global-points --no-keyframes
# Writes OUT_ROOT/NAME/ per run, OUT_ROOT/results.csv (name,method,psnr,ssim,coverage,status) and
# OUT_ROOT/results.md. status is ok, degraded (lvba exit 3: a stage had nothing to optimise, the
# outputs hold its input poses), flagged (fewer than half the frames scored, as the comparison
# scripts flag a peer) or failed. Exit code: 1 if any run failed, else 3 if any was degraded or
# flagged, else 0.
set -uo pipefail
if [ $# -ne 2 ]; then
  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
list=$1 root_out=$2
root=$(cd "$(dirname "$0")/.." && pwd)
lvba=${LVBA_BIN:-$root/build/lvba}
[ -x "$lvba" ] || bash "$root/scripts/setup.sh"
[ -f "$list" ] || { echo "batch_run: $list: list file not found"; exit 2; }
mkdir -p "$root_out"
csv=$root_out/results.csv md=$root_out/results.md
echo "name,method,psnr,ssim,coverage,status" > "$csv.tmp"
{
  echo "| sequence | input PSNR | input SSIM | LiDAR BA PSNR | LiDAR BA SSIM | LVBA PSNR | LVBA SSIM | registered / frames | status |"
  echo "|---|---|---|---|---|---|---|---|---|"
} > "$md.tmp"
failed=0 degraded=0 flagged=0
line_number=0
while IFS= read -r line || [ -n "$line" ]; do
  line_number=$((line_number + 1))
  line=${line%%#*}
  read -r -a fields <<< "$line"
  [ ${#fields[@]} -eq 0 ] && continue
  if [ ${#fields[@]} -lt 2 ]; then
    echo "batch_run: $list:$line_number: expected 'NAME DATASET [CONFIG|-] [options]'"
    failed=1
    continue
  fi
  name=${fields[0]} dataset=${fields[1]} config=${fields[2]:--}
  options=("${fields[@]:3}")
  args=(run --dataset "$dataset" --quiet --out "$root_out/$name" "${options[@]}")
  [ "$config" != "-" ] && args+=(--config "$config")
  echo "== $name"
  "$lvba" "${args[@]}" > "$root_out/$name.txt" 2>&1
  rc=$?
  if [ $rc -eq 0 ] || [ $rc -eq 3 ]; then
    status=ok
    [ $rc -eq 3 ] && status=degraded degraded=1
    report=$root_out/$name/report.json
    # The comparison scripts' rule: a result scored on fewer than half the frames is flagged.
    if jq -e '.metrics.final != null and .metrics.initial != null and .metrics.final.n_images * 2 < .metrics.initial.n_images' \
      "$report" > /dev/null; then
      status=flagged
      flagged=1
    fi
    for pair in "input:initial" "LiDAR BA:after_lidar_ba" "LVBA:final"; do
      jq -r --arg n "$name" --arg m "${pair%%:*}" --arg k "${pair##*:}" \
        --arg st "$status" \
        '.metrics[$k] as $s | if $s == null then "\($n),\($m),,,,skipped" else "\($n),\($m),\($s.psnr),\($s.ssim),\($s.coverage),\($st)" end' \
        "$report" >> "$csv.tmp"
    done
    jq -r --arg n "$name" --arg st "$status" 'def f(x; d): if x == null then "-" else (x * d | round / d | tostring) end;
      .metrics as $m | "| \($n) | \(f($m.initial.psnr; 100)) | \(f($m.initial.ssim; 1000)) | \(f($m.after_lidar_ba.psnr; 100)) | \(f($m.after_lidar_ba.ssim; 1000)) | \(f($m.final.psnr; 100)) | \(f($m.final.ssim; 1000)) | \($m.final.n_images // "-") / \($m.initial.n_images // "-") | \($st) |"' \
      "$report" >> "$md.tmp"
  else
    echo "batch_run: $name failed: $(tail -n 1 "$root_out/$name.txt")"
    echo "$name,,,,,failed" >> "$csv.tmp"
    echo "| $name | - | - | - | - | - | - | - | failed: see $name.txt |" >> "$md.tmp"
    failed=1
  fi
done < "$list"
mv "$csv.tmp" "$csv"
mv "$md.tmp" "$md"
cat "$md"
if [ $failed -ne 0 ]; then exit 1; fi
if [ $degraded -ne 0 ] || [ $flagged -ne 0 ]; then exit 3; fi
exit 0
