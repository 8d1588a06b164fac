// Small tetrahedral organisms for the 3D collision, physics and surface tests: voxel sets
// split into 6 tetrahedra per cube (Kuhn / Freudenthal, conforming across cubes), a ball
// (a box warped radially), a U-shaped two-lobe organism; every tetrahedron positively oriented.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <random>
#include <vector>

namespace sds::test {

struct TetBody {
  std::vector<double> x, y, z, radius;
  std::vector<std::array<std::int32_t, 4>> tets;
  std::vector<std::array<std::int32_t, 2>> edges;  // every edge once, (low, high)
  std::size_t size() const { return x.size(); }
};

inline double signed_volume(const TetBody& b, const std::array<std::int32_t, 4>& t) {
  const double ax = b.x[t[1]] - b.x[t[0]], ay = b.y[t[1]] - b.y[t[0]], az = b.z[t[1]] - b.z[t[0]];
  const double bx = b.x[t[2]] - b.x[t[0]], by = b.y[t[2]] - b.y[t[0]], bz = b.z[t[2]] - b.z[t[0]];
  const double cx = b.x[t[3]] - b.x[t[0]], cy = b.y[t[3]] - b.y[t[0]], cz = b.z[t[3]] - b.z[t[0]];
  return (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6;
}

inline double total_volume(const TetBody& b) {
  double v = 0;
  for (const auto& t : b.tets) v += signed_volume(b, t);
  return v;
}

inline void orient_positive(TetBody& b) {
  for (auto& t : b.tets)
    if (signed_volume(b, t) < 0) std::swap(t[2], t[3]);
}

inline void build_edges(TetBody& b) {
  b.edges.clear();
  for (const auto& t : b.tets)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) b.edges.push_back({std::min(t[i], t[j]), std::max(t[i], t[j])});
  std::sort(b.edges.begin(), b.edges.end());
  b.edges.erase(std::unique(b.edges.begin(), b.edges.end()), b.edges.end());
}

// The cubes (i, j, k), 0 <= i < nx ..., for which `inside` holds, at spacing h from the
// origin; 6 tetrahedra per cube around its main diagonal. Only used grid points become cells
// (radius h/2). `jitter` moves interior points by up to jitter·h.
inline TetBody voxel_body(int nx, int ny, int nz, double h, const std::function<bool(int, int, int)>& inside,
                          double jitter = 0, unsigned seed = 1) {
  TetBody b;
  const auto point = [&](int i, int j, int k) { return (std::int64_t(k) * (ny + 1) + j) * (nx + 1) + i; };
  std::map<std::int64_t, std::int32_t> id;
  const auto cell = [&](int i, int j, int k) {
    auto [it, fresh] = id.emplace(point(i, j, k), static_cast<std::int32_t>(b.x.size()));
    if (fresh) {
      b.x.push_back(i * h);
      b.y.push_back(j * h);
      b.z.push_back(k * h);
      b.radius.push_back(h / 2);
    }
    return it->second;
  };
  static constexpr int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!inside(i, j, k)) continue;
        for (const auto& p : kPerm) {
          std::array<int, 3> c{i, j, k};
          std::array<std::int32_t, 4> t;
          t[0] = cell(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = cell(c[0], c[1], c[2]);
          }
          b.tets.push_back(t);
        }
      }
  if (jitter > 0) {
    // Interior points: all 8 cubes around them are in the set.
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
    for (const auto& [key, v] : id) {
      const int i = static_cast<int>(key % (nx + 1)), j = static_cast<int>(key / (nx + 1) % (ny + 1));
      const int k = static_cast<int>(key / (std::int64_t(nx + 1) * (ny + 1)));
      bool interior = true;
      for (int dk = -1; dk <= 0; ++dk)
        for (int dj = -1; dj <= 0; ++dj)
          for (int di = -1; di <= 0; ++di) {
            const int a = i + di, bb = j + dj, c = k + dk;
            if (a < 0 || bb < 0 || c < 0 || a >= nx || bb >= ny || c >= nz || !inside(a, bb, c)) interior = false;
          }
      const double dx = u(rng), dy = u(rng), dz = u(rng);
      if (interior) b.x[v] += dx, b.y[v] += dy, b.z[v] += dz;
    }
  }
  orient_positive(b);
  build_edges(b);
  return b;
}

inline TetBody box_body(int nx, int ny, int nz, double h, double jitter = 0, unsigned seed = 1) {
  return voxel_body(nx, ny, nz, h, [](int, int, int) { return true; }, jitter, seed);
}

// An n³ box centred on the origin, warped radially onto a ball of the given radius
// (p -> p·|p|∞/|p|₂): topologically a ball, so its boundary is a sphere.
inline TetBody ball_body(int n, double radius) {
  const double h = 2 * radius / n;
  TetBody b = box_body(n, n, n, h);
  for (std::size_t v = 0; v < b.size(); ++v) {
    const double px = b.x[v] - radius, py = b.y[v] - radius, pz = b.z[v] - radius;
    const double inf = std::max({std::abs(px), std::abs(py), std::abs(pz)});
    const double two = std::sqrt(px * px + py * py + pz * pz);
    const double s = two > 0 ? inf / two : 1;
    b.x[v] = px * s, b.y[v] = py * s, b.z[v] = pz * s;
  }
  orient_positive(b);
  return b;
}

// A U: a base of `width` × depth × base cubes and two arms `arm` cubes tall, `gap` cubes apart
// in x (each arm `thick` cubes thick). Arm 0 spans x in [0, thick), arm 1 [thick + gap, 2 thick + gap).
struct UShape {
  int thick = 2, gap = 1, depth = 2, base = 2, arm = 5;
  int width() const { return 2 * thick + gap; }
  int height() const { return base + arm; }
  bool inside(int i, int, int k) const { return k < base || i < thick || i >= thick + gap; }
};

inline TetBody u_body(const UShape& u, double h) {
  return voxel_body(u.width(), u.depth, u.height(), h, [u](int i, int j, int k) { return u.inside(i, j, k); });
}

}  // namespace sds::test
