#!/usr/bin/env bash
# Kernel benchmark: builds (if needed) and runs tests/bench/kernels/bench_kernels.
# Usage: scripts/bench-kernels.sh [SECONDS_PER_MEASUREMENT]
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -d build ]] || bash scripts/build.sh
cmake --build build --target sds_bench_kernels
./build/tests/bench/sds_bench_kernels "${1:-0.3}"
