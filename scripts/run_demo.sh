#!/usr/bin/env bash
# Builds lvba if needed, then runs the demo: a simulated street recording (rough, drifting poses,
# varying exposure) through the whole pipeline, with a before/after table. Output: demo_out/
# (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/lvba demo --out "${1:-demo_out}"
