#!/usr/bin/env bash
# 3D collision detection benchmark (Teschner hashing of cells against ~20,000 tetrahedra;
# target < 5 ms): best/median wall and best CPU time, a table and a JSON line.
# Usage: scripts/bench-collision3d.sh [RUNS]
# SDS_BUILD_DIR selects the build directory (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${SDS_BUILD_DIR:-build}"
cmake --build "$build" --target sds_bench_collision3d
"./$build/tests/surface/sds_bench_collision3d" "${1:-30}"
