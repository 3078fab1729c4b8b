#!/usr/bin/env bash
# A long simulated drive in overlapping chunks with GNU parallel on this machine
# (scripts/chunks_parallel.sh): wall time of the simulation and of the chunked run, the peak
# memory of the largest process (each chunk's and the merge's report.json), and the overlap
# disagreement after alignment (merged report.json `chunks`).
# Usage: bench/long_chunks.sh OUT [FRAMES=2000] [CHUNK=100] [OVERLAP=10] [JOBS=2]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: bench/long_chunks.sh OUT [FRAMES] [CHUNK] [OVERLAP] [JOBS]}
frames=${2:-2000} chunk=${3:-100} overlap=${4:-10} jobs=${5:-2}
lvba=./build/lvba
mkdir -p "$out"
sim=$out/sim_$frames
if [ ! -d "$sim" ]; then
  /usr/bin/time -f "%e %M" -o "$out/sim.time" "$lvba" simulate --out "$sim" --frames "$frames" --width 320 --height 240 \
    --lidar spinning32 --pose-noise 0.05,0.5 --lidar-drift 0.01,0.05 --exposure-range 0.7,1.3 --seed 1 > "$out/sim.log" 2>&1
  read -r wall kb < "$out/sim.time"
  printf "simulate %d frames: %.0f s, %d MiB\n" "$frames" "$wall" "$((kb / 1024))"
fi
rm -rf "$out/chunked"
# Exit 3 (degraded: a chunk past the overlap limit, say) still gives every output: report it.
set +e
/usr/bin/time -f "%e %M" -o "$out/chunked.time" bash scripts/chunks_parallel.sh "$sim" "$out/chunked" "$chunk" "$overlap" "$jobs" \
  --no-keyframes > "$out/chunked.log" 2>&1
rc=$?
set -e
if [ $rc -eq 3 ]; then
  echo "degraded (exit 3):"; jq -r '.degraded[]' "$out/chunked/merged/report.json"
elif [ $rc -ne 0 ]; then
  echo "the chunked run failed (exit $rc): $out/chunked.log"; exit $rc
fi
read -r wall kb < <(tail -n 1 "$out/chunked.time")
largest=$(cat "$out"/chunked/plan/run_*/report.json "$out/chunked/merged/report.json" | jq -s 'map(.peak_rss_mib) | max')
printf "chunks_parallel.sh, %d frames in chunks of %d (overlap %d), %d jobs: %.0f s wall, largest process %s MiB\n" \
  "$frames" "$chunk" "$overlap" "$jobs" "$wall" "$largest"
jq -r '.chunks | [.[1:][] | .overlap_translation_m] as $t | [.[1:][] | .overlap_rotation_deg] as $r
  | "\(length) chunks; overlap disagreement after alignment: median \($t | sort | .[length / 2 | floor] * 1000 | round / 10) cm / \($r | sort | .[length / 2 | floor] * 1000 | round / 1000) deg, max \($t | max * 1000 | round / 10) cm / \($r | max * 1000 | round / 1000) deg"' \
  "$out/chunked/merged/report.json"
jq -r '.stages | map(select(.stage | startswith("merge") or startswith("write"))) | map("\(.stage) \(.seconds * 10 | round / 10) s") | join(", ")' \
  "$out/chunked/merged/report.json"
