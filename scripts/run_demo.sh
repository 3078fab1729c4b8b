#!/usr/bin/env bash
# Builds lvba if needed, then runs the demo on the built-in simulated scene.
# Until the simulator and pipeline land (issues 3-7) the demo is the CLI's help.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/lvba --help
