// topo3d::Space: the live cells in a uniform grid (a counting sort by grid cell), for the
// flips that must not take in space holding a cell.
#include "topology3d/detail.h"
#include "topology3d/topology3d.h"

#include <algorithm>
#include <cmath>

namespace sds::topo3d {

void Space::build() {
  built_ = true;
  const Complex& k = *k_;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  double radii = 0;
  std::size_t n = 0;
  for (CellIndex c = 0; c < k.cell_slots(); ++c) {
    if (!k.alive(c)) continue;
    const Eigen::Vector3d p = detail::pos(k, c);
    if (!p.allFinite()) continue;  // (never inside anything)
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    radii += k.radius(c);
    ++n;
  }
  cells_.clear();
  start_.assign(2, 0);
  dims_ = {1, 1, 1};
  if (n == 0) return;
  // A grid cell about an edge long (two radii), made coarser if the organism's box would hold
  // more than a few grid cells per cell (a sprawling organism).
  const Eigen::Vector3d extent = hi - lo;
  h_ = std::max(2 * radii / double(n), 1e-12 * std::max(1.0, extent.maxCoeff()));
  auto count = [&](double h) {
    double g = 1;
    for (int a = 0; a < 3; ++a) g *= std::floor(extent[a] / h) + 1;
    return g;
  };
  const double budget = 4.0 * double(n) + 64;
  if (!(std::isfinite(h_) && h_ > 0 && extent.allFinite())) h_ = INFINITY;  // one grid cell
  while (count(h_) > budget) h_ *= 1.25;
  lo_ = lo;
  for (int a = 0; a < 3; ++a) {
    const double q = extent[a] / h_;
    dims_[a] = q >= 0 && q <= budget ? std::int64_t(q) + 1 : 1;  // (NaN, from an infinite extent: 1)
  }
  const std::size_t grid = std::size_t(dims_[0] * dims_[1] * dims_[2]);
  start_.assign(grid + 1, 0);
  auto bucket = [&](const Eigen::Vector3d& p) {
    std::int64_t i[3];
    for (int a = 0; a < 3; ++a) i[a] = index(a, p[a]);
    return std::size_t(i[0] + dims_[0] * (i[1] + dims_[1] * i[2]));
  };
  for (CellIndex c = 0; c < k.cell_slots(); ++c)
    if (k.alive(c) && detail::pos(k, c).allFinite()) ++start_[bucket(detail::pos(k, c)) + 1];
  for (std::size_t g = 0; g < grid; ++g) start_[g + 1] += start_[g];
  cells_.resize(n);
  std::vector<std::int32_t> at(start_.begin(), start_.end() - 1);
  for (CellIndex c = 0; c < k.cell_slots(); ++c)
    if (k.alive(c) && detail::pos(k, c).allFinite()) cells_[std::size_t(at[bucket(detail::pos(k, c))]++)] = c;
}

std::int64_t Space::index(int axis, double v) const {
  const double q = (v - lo_[axis]) / h_;
  if (!(q >= 0)) return 0;  // (below the grid, or NaN)
  if (q >= double(dims_[axis] - 1)) return dims_[axis] - 1;
  return std::int64_t(q);
}

bool Space::occupied(const Simplex& t) {
  if (!built_) build();
  const Complex& k = *k_;
  Eigen::Vector3d p[4];
  for (int i = 0; i < 4; ++i) {
    p[i] = detail::pos(k, t[i]);
    if (!p[i].allFinite()) return false;  // (no interior to speak of)
  }
  auto orient = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    return (b - a).cross(c - a).dot(d - a);
  };
  const double whole = orient(p[0], p[1], p[2], p[3]);
  if (!(std::abs(whole) > 0)) return false;
  const double sign = whole > 0 ? 1 : -1;
  auto inside = [&](CellIndex c) {
    if (c == t[0] || c == t[1] || c == t[2] || c == t[3]) return false;
    const Eigen::Vector3d q = detail::pos(k, c);
    if (!(sign * orient(q, p[1], p[2], p[3]) > 0 && sign * orient(p[0], q, p[2], p[3]) > 0 &&
          sign * orient(p[0], p[1], q, p[3]) > 0 && sign * orient(p[0], p[1], p[2], q) > 0))
      return false;
    // A neighbour of a corner inside is a local fold (the repair's business), not another part.
    for (int i = 0; i < 4; ++i)
      if (k.adjacent(c, t[i])) return false;
    return true;
  };
  Eigen::Vector3d lo = p[0], hi = p[0];
  for (int i = 1; i < 4; ++i) lo = lo.cwiseMin(p[i]), hi = hi.cwiseMax(p[i]);
  std::int64_t from[3], to[3];
  for (int a = 0; a < 3; ++a) {
    from[a] = index(a, lo[a]);
    to[a] = index(a, hi[a]);
  }
  for (std::int64_t z = from[2]; z <= to[2]; ++z)
    for (std::int64_t y = from[1]; y <= to[1]; ++y)
      for (std::int64_t x = from[0]; x <= to[0]; ++x) {
        const std::size_t g = std::size_t(x + dims_[0] * (y + dims_[1] * z));
        for (std::int32_t j = start_[g]; j < start_[g + 1]; ++j)
          if (inside(cells_[std::size_t(j)])) return true;
      }
  return false;
}

}  // namespace sds::topo3d
