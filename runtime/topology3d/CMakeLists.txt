# topology3d/: see the README of this directory (filled in by its owner).
