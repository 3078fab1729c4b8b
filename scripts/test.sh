#!/usr/bin/env bash
# Builds (installing what is missing) and runs the whole test suite with ctest.
# Usage: scripts/test.sh [--asan] [--quick] [extra ctest args]
#   --quick: only the tests labelled unit (no data, no whole runs); labels: unit, integration, data.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=build
setup_args=()
if [ "${1:-}" = "--asan" ]; then
  build_dir=build-asan
  setup_args=(--asan)
  shift
  # Any report fails the test that triggered it: UBSan otherwise prints and carries on.
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
  export ASAN_OPTIONS="detect_leaks=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
fi
label_args=()
if [ "${1:-}" = "--quick" ]; then
  label_args=(-L unit)
  shift
fi
bash scripts/setup.sh "${setup_args[@]}"
export LVBA_DATA_DIR="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
jobs=$(nproc 2>/dev/null || echo 2)
cd "$build_dir"
ctest --output-on-failure -j "$jobs" "${label_args[@]}" "$@"
