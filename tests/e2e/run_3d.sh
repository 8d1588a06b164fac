#!/usr/bin/env bash
# End-to-end `sdsc run` in 3D (issue 5): a small growing, dividing, moving, dying 3D organism
# runs; its VTU frames hold valid, positively oriented tetrahedra and every array; the PLY and
# OBJ surfaces are watertight, consistently oriented and closed (Euler characteristic 2); the PNG
# preview exists; stats.csv has a row per frame; the run is deterministic across --threads and
# --interpret agrees with the JIT to 1e-9; 2D-only and 3D-only formats are refused with exit 2;
# and the limb-bud example grows a bud longer than it is wide.
set -euo pipefail
exec python3 "$(dirname "$0")/run_3d.py" "$@"
