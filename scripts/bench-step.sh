#!/usr/bin/env bash
# Full-step benchmark of the 2D runtime (10^3..10^6 cells, with and without divisions,
# per-stage breakdown, bytes/cell, diffusion bytes/s against STREAM triad, divisions/s).
# Usage: scripts/bench-step.sh [SECONDS_PER_MEASUREMENT] [MAX_CELLS] [THREADS] [MIN_CELLS] [CASE] [ROUNDS]
# (CASE: run only the cases whose name contains it, e.g. segmentation; ROUNDS, default 3: the
# segmentation sizes are measured in that many interleaved rounds, each size once per round, and
# reported as the median round, so a slow phase of the host falls on every size alike)
# SDS_BUILD_DIR selects the build directory (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${SDS_BUILD_DIR:-build}"
[[ -d "$build" ]] || bash scripts/build.sh
cmake --build "$build" --target sds_bench_step
"./$build/tests/bench/sds_bench_step" "${1:-2}" "${2:-1000000}" "${3:-2}" "${4:-1000}" "${5:-}" "${6:-3}"
