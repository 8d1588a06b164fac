#!/usr/bin/env bash
# First README command: install, build, and run sdsc on the default example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh
./build/cli/sdsc check examples/segmentation.genome && echo "examples/segmentation.genome: ok"
