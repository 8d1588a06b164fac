#!/usr/bin/env bash
# Full 3D step benchmark (issue 5): 10^3..10^5 cells by default (pass 1000000 for 10^6),
# with and without divisions, per-stage breakdown, table + one JSON line.
# Usage: scripts/bench-step3d.sh [SECONDS_PER_MEASUREMENT] [MAX_CELLS] [THREADS] [MIN_CELLS] [CASE] [ROUNDS]
# (CASE: steady3d or grow3d; ROUNDS, default 1: steady3d's sizes in that many interleaved rounds,
# each size once per round, reported as the median round)
# SDS_BUILD_DIR selects the build directory (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${SDS_BUILD_DIR:-build}"
[[ -d "$build" ]] || bash scripts/build.sh
cmake --build "$build" --target sds_bench_step3d
"./$build/tests/bench/sds_bench_step3d" "${1:-3}" "${2:-100000}" "${3:-2}" "${4:-1000}" "${5:-}" "${6:-1}"
