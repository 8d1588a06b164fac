#include "io/surface_frame.h"

#include "io/text.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sds::io {

Result validate(const SurfaceFrame& f) {
  const std::size_t n = f.vertex_count();
  auto bad = [](const std::string& why) { return Result::failure("invalid surface frame: " + why); };
  if (f.y.size() != n || f.z.size() != n)
    return bad("x, y, z have " + std::to_string(n) + ", " + std::to_string(f.y.size()) + ", " +
               std::to_string(f.z.size()) + " values");
  const bool normals = !f.nx.empty() || !f.ny.empty() || !f.nz.empty();
  if (normals && (f.nx.size() != n || f.ny.size() != n || f.nz.size() != n))
    return bad("normals must have one value per vertex (" + std::to_string(n) + ") or none");
  if (!f.scalar.empty() && f.scalar.size() != n)
    return bad("the scalar has " + std::to_string(f.scalar.size()) + " values for " + std::to_string(n) + " vertices");
  for (std::size_t t = 0; t < f.triangles.size(); ++t)
    for (std::int32_t v : f.triangles[t])
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        return bad("triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) + " of " +
                   std::to_string(n));
  return Result::success();
}

void colour_range(const SurfaceFrame& f, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (double v : f.scalar)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (f.range_min) lo = *f.range_min;
  if (f.range_max) hi = *f.range_max;
  if (!(hi > lo)) hi = lo + 1;
}

std::string colour_legend(const SurfaceFrame& f) {
  double lo, hi;
  colour_range(f, lo, hi);
  std::string name = f.scalar_name.empty() ? "scalar" : f.scalar_name;
  for (char& c : name)
    if (c == '\n' || c == '\r') c = ' ';
  return "viridis of " + name + " in [" + number(lo) + ", " + number(hi) + "]";
}

std::vector<Rgb> vertex_colours(const SurfaceFrame& f) {
  std::vector<Rgb> colours(f.vertex_count(), viridis(0.5));
  if (f.scalar.empty()) return colours;
  double lo, hi;
  colour_range(f, lo, hi);
  for (std::size_t v = 0; v < colours.size(); ++v) colours[v] = viridis((f.scalar[v] - lo) / (hi - lo));
  return colours;
}

}  // namespace sds::io
