#!/usr/bin/env bash
# Builds lvba if needed, then runs the demo on the built-in simulated scene.
# Until the pipeline lands (issues 4-7) the demo simulates a street recording and shows what the
# dataset loader sees in it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
out="${1:-demo_out}"
./build/lvba simulate --out "$out/dataset" --frames 40
./build/lvba inspect --dataset "$out/dataset"
echo "demo: simulated recording in $out/dataset (images in $out/dataset/camera/images)"
