#!/usr/bin/env bash
# Builds (installing what is missing) and runs the whole test suite with ctest.
# Usage: scripts/test.sh [--asan] [extra ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=build
setup_args=()
if [ "${1:-}" = "--asan" ]; then
  build_dir=build-asan
  setup_args=(--asan)
  shift
fi
bash scripts/setup.sh "${setup_args[@]}"
export LVBA_DATA_DIR="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
jobs=$(nproc 2>/dev/null || echo 2)
cd "$build_dir"
ctest --output-on-failure -j "$jobs" "$@"
