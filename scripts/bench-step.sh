#!/usr/bin/env bash
# Full-step benchmark of the 2D runtime (10^3..10^6 cells, per-stage breakdown).
# Usage: scripts/bench-step.sh [SECONDS_PER_MEASUREMENT] [MAX_CELLS]
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -d build ]] || bash scripts/build.sh
cmake --build build --target sds_bench_step
./build/tests/bench/sds_bench_step "${1:-2}" "${2:-1000000}"
