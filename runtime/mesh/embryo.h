// Initial embryos for tests and early runs: simple structured triangulations (a rectangle,
// a disk) with optional jitter, and an orientation-preserving smoothing pass.
#pragma once

#include "complex/complex.h"

#include <cstdint>

namespace sds::mesh {

// A rectangle of nx x ny squares of side `spacing`, each split into two triangles (diagonals
// alternate, so interior valence is 6 or 4/8 in a checkerboard). Cells get radius spacing/2.
// Each cell is then moved by up to jitter·spacing per axis, a move kept only if every
// incident triangle stays positively oriented.
Complex rect_embryo(int nx, int ny, double spacing = 1.0, double jitter = 0.0, std::uint64_t seed = 1);

// A disk of `rings` concentric rings around a centre cell (ring k has 6k cells at radius
// k·spacing), consecutive rings zipped together by angle. Radius and jitter as above.
Complex disk_embryo(int rings, double spacing = 1.0, double jitter = 0.0, std::uint64_t seed = 1);

// Moves every interior cell part of the way (`step` in (0,1]) to the mean of its neighbours,
// keeping a move only if every incident triangle stays well shaped. Returns the cells moved.
int smooth(Complex& k, int iterations = 1, double step = 0.5);

}  // namespace sds::mesh
