#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz: COLMAP .bin and .txt models, scans in .bin/.pcd/.ply,
# the folder format, ROS message definitions and messages, chunk plans, chunk run reports) with
# clang + ASan + UBSan in build-fuzz/ and runs each for a bounded time.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 60)] [TARGET ...]
#   targets: colmap_binary colmap_text scans folder_format ros_messages chunk_plan chunk_report
#   (default: all)
# The corpus grows in build-fuzz/corpus/TARGET (seeded from the target's own valid files); a
# crashing input lands in build-fuzz/crashes/TARGET/ and the script exits 1. Fix the bug, then copy
# the input to tests/fuzz/regressions/TARGET/: fuzz_regression_tests replays it in every test run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(colmap_binary colmap_text scans folder_format ros_messages chunk_plan chunk_report)

missing=()
for p in clang libclang-rt-14-dev libomp-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
bash scripts/setup.sh >/dev/null  # the other build dependencies

jobs=$(nproc 2>/dev/null || echo 2)
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLVBA_FUZZ=ON >/dev/null
cmake --build build-fuzz -j "$jobs" --target "${targets[@]/#/fuzz_}"

export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
status=0
for t in "${targets[@]}"; do
  bin=build-fuzz/tests/fuzz/fuzz_$t
  corpus=build-fuzz/corpus/$t crashes=build-fuzz/crashes/$t
  mkdir -p "$corpus" "$crashes"
  [ -n "$(ls -A "$corpus")" ] || LVBA_FUZZ_WRITE_SEEDS="$corpus" "$bin"
  echo "== fuzz_$t: ${seconds} s"
  # -rss_limit_mb: a count field that makes a reader allocate gigabytes is a bug too.
  if ! "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
      -artifact_prefix="$crashes/" "$corpus" 2> "build-fuzz/fuzz_$t.log"; then
    status=1
    echo "fuzz_$t: FAILED, see build-fuzz/fuzz_$t.log and $crashes/"
    tail -n 30 "build-fuzz/fuzz_$t.log"
  else
    grep -E "stat::number_of_executed_units|cov: " "build-fuzz/fuzz_$t.log" | tail -n 2
  fi
done
exit $status
