#!/usr/bin/env bash
# How `lvba run` grows with the recording: simulated street drives of 25, 50, 100, 200 and 400
# keyframes (320x240, spinning32, the demo's pose noise and exposure range), one run each with
# --no-eval; then the longest again in chunks (--chunk 100 --overlap 10 --jobs 2). Prints one
# table row per run (wall time, peak RSS, stage times, residual blocks, LM iterations) and writes
# OUT/growth.tsv and OUT/growth.svg (wall time and peak memory against keyframes).
# Usage: bench/growth.sh OUT [SIZES="25 50 100 200 400"]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: bench/growth.sh OUT [SIZES]}
sizes=${2:-25 50 100 200 400}
mkdir -p "$out"
lvba=./build/lvba
tsv=$out/growth.tsv
printf "keyframes\tmode\twall_s\tpeak_rss_mib\tlidar_s\tvisual_s\toutputs_s\tresidual_blocks\tscene_points\tvisual_lm_iterations\tlidar_lm_iterations\n" > "$tsv"
row() {  # keyframes mode time_file report
  read -r wall kb < "$3"
  jq -r --arg k "$1" --arg m "$2" --arg w "$wall" --arg r "$((kb / 1024))" '
    def t(name): [.stages[] | select(.stage | startswith(name)) | .seconds] | add // 0 | . * 10 | round / 10;
    [$k, $m, $w, $r, t("lidar stage"), t("visual stage"), t("write outputs"), .counts.residual_blocks,
     .counts.scene_points, .counts.visual_lm_iterations, .counts.lidar_lm_iterations] | @tsv' "$4" >> "$tsv"
}
for n in $sizes; do
  sim=$out/sim_$n
  [ -d "$sim" ] || "$lvba" simulate --out "$sim" --frames "$n" --width 320 --height 240 --lidar spinning32 \
    --pose-noise 0.05,0.5 --lidar-drift 0.01,0.05 --exposure-range 0.7,1.3 --seed 1 > /dev/null 2>&1
  /usr/bin/time -f "%e %M" -o "$out/time_$n" "$lvba" run --dataset "$sim" --no-keyframes --no-eval --quiet \
    --out "$out/run_$n" > "$out/log_$n" 2>&1
  row "$n" single "$out/time_$n" "$out/run_$n/report.json"
  tail -n 1 "$tsv"
done
last=${sizes##* }
/usr/bin/time -f "%e %M" -o "$out/time_${last}_chunked" "$lvba" run --dataset "$out/sim_$last" --no-keyframes --no-eval \
  --quiet --chunk 100 --overlap 10 --jobs 2 --out "$out/run_${last}_chunked" > "$out/log_${last}_chunked" 2>&1
# The parent's peak RSS; each chunk process's own peak is in its report (max over chunks added).
chunk_peak=$(jq -s 'map(.peak_rss_mib) | max | round' "$out/run_${last}_chunked"/chunks/run_*/report.json)
row "$last" "chunked(100/10, child peak ${chunk_peak} MiB)" "$out/time_${last}_chunked" "$out/run_${last}_chunked/report.json"
tail -n 1 "$tsv"
column -t -s $'\t' "$tsv"

# The plot: two panels (wall time, peak RSS) against keyframes, log-log, drawn as plain SVG.
awk -F'\t' -v out="$out/growth.svg" '
  NR > 1 && $2 == "single" { n[++k] = $1; w[k] = $3; m[k] = $4 }
  END {
    W = 360; H = 260; L = 60; B = 40;
    printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"11\">\n", 2 * W, H + 20 > out
    for (p = 0; p < 2; p++) {
      x0 = p * W; lo = 1e30; hi = 0
      for (i = 1; i <= k; i++) { v = (p == 0 ? w[i] : m[i]); if (v < lo) lo = v; if (v > hi) hi = v }
      llo = log(lo) / log(10) - 0.1; lhi = log(hi) / log(10) + 0.1
      nlo = log(n[1]) / log(10) - 0.1; nhi = log(n[k]) / log(10) + 0.1
      printf "<rect x=\"%d\" y=\"10\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#888\"/>\n", x0 + L, W - L - 10, H - B - 10 > out
      printf "<text x=\"%d\" y=\"%d\">%s (log) vs keyframes (log)</text>\n", x0 + L, H + 10, (p == 0 ? "wall time, s" : "peak RSS, MiB") > out
      pts = ""
      for (i = 1; i <= k; i++) {
        v = (p == 0 ? w[i] : m[i])
        x = x0 + L + (log(n[i]) / log(10) - nlo) / (nhi - nlo) * (W - L - 10)
        y = 10 + (H - B - 10) * (1 - (log(v) / log(10) - llo) / (lhi - llo))
        pts = pts sprintf("%.1f,%.1f ", x, y)
        printf "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"#c33\"/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n", x, y, x + 4, y - 4, v > out
        printf "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%s</text>\n", x, H - B + 14, n[i] > out
      }
      printf "<polyline points=\"%s\" fill=\"none\" stroke=\"#c33\"/>\n", pts > out
    }
    print "</svg>" > out
  }' "$tsv"
echo "growth: $tsv, $out/growth.svg"
