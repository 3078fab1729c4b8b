#!/usr/bin/env bash
# Builds and runs the micro-benchmarks (Google Benchmark): photometric residual + Jacobian per
# patch size, BALM2 plane cost + Hessian per voxel, the map renderer (points, splat). Not part of the default build.
# Usage: bench/micro.sh [--benchmark_filter=REGEX ...]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --build build -j"$(nproc)" --target micro_benchmarks > /dev/null
./build/bench/micro/micro_benchmarks "$@"
