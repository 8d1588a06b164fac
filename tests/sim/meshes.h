// Small triangulated meshes for the simulation tests: structured grids of a rectangle
// (optionally jittered), counter-clockwise triangles, and their edges.
#pragma once

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace sds::test {

struct Mesh2 {
  std::vector<double> x, y;
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<std::array<std::int32_t, 2>> edges;
  int nx = 0, ny = 0;  // grid points along x and y; cell (i, j) has index j * nx + i
  int size() const { return static_cast<int>(x.size()); }
};

inline std::vector<std::array<std::int32_t, 2>> edges_of(const std::vector<std::array<std::int32_t, 3>>& tris) {
  std::vector<std::array<std::int32_t, 2>> edges;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      std::int32_t a = t[k], b = t[(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

// nx × ny points at spacing h, interior points moved by up to jitter·h; each square split
// along alternating diagonals (direction-balanced), or with `delaunay` along the diagonal
// that makes the pair Delaunay (angles opposite the diagonal sum to at most π), as the mesh
// maintenance's flips would leave it.
inline Mesh2 grid(int nx, int ny, double h, double jitter = 0, unsigned seed = 1, bool delaunay = false) {
  Mesh2 m;
  m.nx = nx;
  m.ny = ny;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const bool interior = i > 0 && j > 0 && i < nx - 1 && j < ny - 1;
      m.x.push_back(i * h + (interior ? jitter * h * u(rng) : 0));
      m.y.push_back(j * h + (interior ? jitter * h * u(rng) : 0));
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const std::int32_t a = j * nx + i, b = a + 1, c = a + nx + 1, d = a + nx;
      bool diagonal_ac = (i + j) % 2 == 0;
      if (delaunay) {
        auto angle = [&](std::int32_t p, std::int32_t q, std::int32_t r) {  // at p in triangle pqr
          const double ux = m.x[q] - m.x[p], uy = m.y[q] - m.y[p], vx = m.x[r] - m.x[p], vy = m.y[r] - m.y[p];
          return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy);
        };
        diagonal_ac = angle(b, c, a) + angle(d, a, c) <= angle(a, b, d) + angle(c, d, b);
      }
      if (diagonal_ac) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  m.edges = edges_of(m.triangles);
  return m;
}

}  // namespace sds::test

namespace sds::test {

// A patch of the triangular lattice (every cell of valence <= 6, equilateral triangles of
// side h): the rest state of cells of radius h/2 exists and is this lattice.
inline Mesh2 lattice(int nx, int ny, double h) {
  Mesh2 m;
  m.nx = nx;
  m.ny = ny;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.x.push_back(i * h + (j % 2 ? h / 2 : 0));
      m.y.push_back(j * h * 0.8660254037844386);
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const std::int32_t a = j * nx + i, b = a + 1, c = a + nx + 1, d = a + nx;
      if (j % 2 == 0) {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      } else {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      }
    }
  m.edges = edges_of(m.triangles);
  return m;
}

struct Mesh3 {
  std::vector<double> x, y, z;
  std::vector<std::array<std::int32_t, 4>> tetrahedra;
  int size() const { return static_cast<int>(x.size()); }
};

// nx × ny × nz points at spacing h, every cube cut into the 6 tetrahedra of the Kuhn
// (Freudenthal) subdivision around its main diagonal, each positively oriented.
inline Mesh3 cube_grid(int nx, int ny, int nz, double h, double jitter = 0, unsigned seed = 1) {
  Mesh3 m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto id = [&](int i, int j, int k) { return static_cast<std::int32_t>((k * ny + j) * nx + i); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const bool interior = i > 0 && j > 0 && k > 0 && i < nx - 1 && j < ny - 1 && k < nz - 1;
        const double s = interior ? jitter * h : 0;
        m.x.push_back(i * h + s * u(rng));
        m.y.push_back(j * h + s * u(rng));
        m.z.push_back(k * h + s * u(rng));
      }
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i)
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          std::array<std::int32_t, 4> t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          // orient positively
          auto at = [&](int v, int d) { return d == 0 ? m.x[t[v]] : d == 1 ? m.y[t[v]] : m.z[t[v]]; };
          double e[3][3];
          for (int v = 0; v < 3; ++v)
            for (int d = 0; d < 3; ++d) e[v][d] = at(v + 1, d) - at(0, d);
          const double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                             e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                             e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
          if (det < 0) std::swap(t[2], t[3]);
          m.tetrahedra.push_back(t);
        }
  return m;
}

}  // namespace sds::test
