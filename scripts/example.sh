#!/usr/bin/env bash
# First README command: install, build, and run sdsc on the default example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh
./build/cli/sdsc run examples/segmentation.genome --steps 1000 --every 100 --format vtu,svg,png,csv
echo "open out/segmentation/series.pvd in ParaView, or look at out/segmentation/frames/step_001000.png"
