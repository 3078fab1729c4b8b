#!/usr/bin/env bash
# The long fault matrix: tests/fault_matrix_test.cc with every input file also cut at CUTS more
# lengths, evenly spaced (default 20), through the built binary. Prints each input kind's cases,
# clean errors, complete runs and exit codes, and the total; exits 1 on any failed case.
# Usage: bash bench/fault_matrix.sh [CUTS]   (after scripts/setup.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
export LVBA_DATA_DIR="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}"
LVBA_FAULT_MATRIX_CUTS="${1:-20}" build/tests/fault_matrix_tests | grep -E "^fault matrix|FAILED|Failure|PASSED"
