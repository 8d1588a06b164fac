#!/usr/bin/env bash
# End-to-end 2D embryos through `sdsc run`: disk, ellipse, rect and mesh("outline") start with
# about the requested cell count and well-shaped, positive triangles; a bad outline file gives
# a file:line error; a U whose arms a `move` pushes together stays free of interpenetration
# with world.collisions = true and interpenetrates with it false.
set -euo pipefail
exec python3 "$(dirname "$0")/embryo_shapes.py" "$@"
