#!/usr/bin/env bash
# End-to-end `sdsc run` in 2D: every 2D example and a growing test organism
# run; the outputs parse (VTU triangles valid and positively oriented, every
# protein/state/gene/tissue array present; SVG well-formed with a region per
# cell; PVD lists the frames; stats.csv rows); runs are deterministic across
# --threads and agree between --interpret and the JIT; failures exit 3 and
# keep the frames already written.
set -euo pipefail
exec python3 "$(dirname "$0")/run_2d.py" "$@"
