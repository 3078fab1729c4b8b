#!/usr/bin/env bash
# Wall time of `lvba simulate` (default rig: 640x480, spinning64) for a frame count.
# Usage: bench/simulate.sh [FRAMES] ; prints one line per run, three runs.
set -euo pipefail
cd "$(dirname "$0")/.."
frames="${1:-40}"
out=$(mktemp -d)
for run in 1 2 3; do
  start=$(date +%s.%N)
  ./build/lvba simulate --out "$out/sim" --frames "$frames" >/dev/null 2>&1
  end=$(date +%s.%N)
  printf "simulate frames=%s run=%s wall=%.2f s\n" "$frames" "$run" "$(echo "$end - $start" | bc)"
done
rm -rf "$out"
