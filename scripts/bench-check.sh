#!/usr/bin/env bash
# Benchmarks `sdsc check` on generated genomes of 2,500 to 80,000 lines and
# prints a table and one JSON line. Builds first if needed (into $BUILD_DIR,
# default build/, Release with debug info).
#   bash scripts/bench-check.sh [--runs N] [--sizes 2500,5000,...]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
if [[ ! -f "$BUILD_DIR/build.ninja" && ! -f "$BUILD_DIR/Makefile" ]]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
fi
cmake --build "$BUILD_DIR" --target sdsc -j"$(nproc)"
exec python3 tests/bench/bench_check.py "$BUILD_DIR/cli/sdsc" "$@"
