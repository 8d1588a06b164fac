// Spatially coherent numbering of points: embryos number their cells along a space-filling
// curve so that a cell's neighbours have nearby indices. Every per-cell pass of the step that
// gathers from neighbours (physics, diffusion, the kernel's neighbour reductions) then reads
// memory that is already in cache instead of one cache miss per neighbour.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

namespace sds {

// Position of (x, y) on the Hilbert curve through a 2^bits × 2^bits grid.
inline std::uint64_t hilbert_index_2d(std::uint32_t x, std::uint32_t y, int bits) {
  const std::uint32_t n = std::uint32_t(1) << bits;
  std::uint64_t d = 0;
  for (std::uint32_t s = n >> 1; s > 0; s >>= 1) {
    const std::uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
    d += std::uint64_t(s) * s * ((3 * rx) ^ ry);
    if (ry == 0) {  // rotate the quadrant so the curve stays continuous
      if (rx == 1) {
        x = n - 1 - x;
        y = n - 1 - y;
      }
      std::swap(x, y);
    }
  }
  return d;
}

// Morton (Z-order) index of a 3D grid point, 21 bits per axis.
inline std::uint64_t morton_index_3d(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  auto spread = [](std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
  };
  return spread(x) | spread(y) << 1 | spread(z) << 2;
}

// The order in which to number `points` (Dim coordinates each): order[k] is the point that
// gets index k. Hilbert order in 2D, Morton order in 3D, over the points' bounding box; ties
// (and non-finite coordinates, placed first) keep their input order, so the result is
// deterministic.
template <int Dim>
std::vector<std::size_t> spatial_order(std::span<const std::array<double, Dim>> points) {
  static_assert(Dim == 2 || Dim == 3);
  constexpr int kBits = Dim == 2 ? 16 : 21;
  std::array<double, Dim> lo, hi;
  lo.fill(INFINITY);
  hi.fill(-INFINITY);
  for (const auto& p : points)
    for (int k = 0; k < Dim; ++k)
      if (std::isfinite(p[k])) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  double extent = 0;
  for (int k = 0; k < Dim; ++k) extent = std::max(extent, hi[k] - lo[k]);
  const double cells = double((std::uint32_t(1) << kBits) - 1);
  const double scale = extent > 0 ? cells / extent : 0.0;
  std::vector<std::uint64_t> key(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint32_t g[Dim];
    bool finite = true;
    for (int k = 0; k < Dim; ++k) {
      finite = finite && std::isfinite(points[i][k]);
      const double q = finite ? (points[i][k] - lo[k]) * scale : 0.0;
      g[k] = std::uint32_t(std::clamp(q, 0.0, cells));
    }
    if (!finite) {
      key[i] = 0;
    } else if constexpr (Dim == 2) {
      key[i] = 1 + hilbert_index_2d(g[0], g[1], kBits);
    } else {
      key[i] = 1 + morton_index_3d(g[0], g[1], g[2]);
    }
  }
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace sds
