// The plain description of one 3D surface output (spec §7 frames/step_NNNNNN.ply/.obj/.png):
// a triangle mesh, optional vertex normals, and one optional scalar per vertex that the
// writers colour on viridis. The io library knows nothing of how the surface was made.
#pragma once

#include "io/colormap.h"
#include "io/result.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sds::io {

struct SurfaceFrame {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<double> x, y, z;                         // one per vertex
  std::vector<double> nx, ny, nz;                      // unit vertex normals, or all empty
  std::vector<std::array<std::int32_t, 3>> triangles;  // counter-clockwise seen from outside
  std::vector<double> scalar;                          // one per vertex, or empty (uniform colour)
  std::string scalar_name;                             // what the scalar is ("radius", a protein)
  std::optional<double> range_min, range_max;          // colour range; default: the scalar's range

  std::size_t vertex_count() const { return x.size(); }
};

// Checks what the writers rely on: per-vertex arrays of one size, indices in range.
Result validate(const SurfaceFrame& frame);

// The colour range [lo, hi] (hi > lo) of the frame's scalar: its finite min and max unless
// range_min/range_max are given; [0, 1] without a scalar.
void colour_range(const SurfaceFrame& frame, double& lo, double& hi);

// "viridis of NAME in [lo, hi]" for the writers' header comments (one line; "scalar" when
// the frame names none).
std::string colour_legend(const SurfaceFrame& frame);

// Per-vertex colours: viridis of (scalar − lo)/(hi − lo); a uniform mid-viridis without a scalar.
std::vector<Rgb> vertex_colours(const SurfaceFrame& frame);

}  // namespace sds::io
