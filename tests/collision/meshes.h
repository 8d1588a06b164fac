// Small 2D meshes for the collision tests: triangulated squares (grids), a U-shaped strip,
// their boundary edges, and an O(n²) reference detector.
#pragma once

#include "collision/collision.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <vector>

namespace sds::test {

struct Body {
  std::vector<double> x, y, radius;
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<std::array<std::int32_t, 2>> boundary;
  std::vector<int> part;  // which part (0, 1, ...) each cell was built in
  int size() const { return static_cast<int>(x.size()); }
  collision::Mesh mesh() const { return {x, y, radius, boundary, triangles}; }
};

// Edges in exactly one triangle, oriented as the triangle has them.
inline std::vector<std::array<std::int32_t, 2>> boundary_of(const std::vector<std::array<std::int32_t, 3>>& tris) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> count;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++count[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  std::vector<std::array<std::int32_t, 2>> out;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      std::int32_t a = t[k], b = t[(k + 1) % 3];
      if (count[{std::min(a, b), std::max(a, b)}] == 1) out.push_back({a, b});
    }
  return out;
}

inline void orient_ccw(Body& m, std::array<std::int32_t, 3>& t) {
  const double area = (m.x[t[1]] - m.x[t[0]]) * (m.y[t[2]] - m.y[t[0]]) - (m.y[t[1]] - m.y[t[0]]) * (m.x[t[2]] - m.x[t[0]]);
  if (area < 0) std::swap(t[1], t[2]);
}

// Appends an nx × ny grid at spacing h from (x0, y0), rotated by angle about its corner,
// interior points jittered by up to jitter·h; radius h/2 (edges at rest length).
inline void add_grid(Body& m, int nx, int ny, double h, double x0, double y0, double angle = 0, double jitter = 0,
                     unsigned seed = 1) {
  const std::int32_t base = m.size();
  const int part = m.part.empty() ? 0 : m.part.back() + 1;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double c = std::cos(angle), s = std::sin(angle);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const bool interior = i > 0 && j > 0 && i < nx - 1 && j < ny - 1;
      const double px = i * h + (interior ? jitter * h * u(rng) : 0), py = j * h + (interior ? jitter * h * u(rng) : 0);
      m.x.push_back(x0 + c * px - s * py);
      m.y.push_back(y0 + s * px + c * py);
      m.radius.push_back(h / 2);
      m.part.push_back(part);
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const std::int32_t a = base + j * nx + i, b = a + 1, cc = a + nx + 1, d = a + nx;
      std::array<std::int32_t, 3> t1, t2;
      if ((i + j) % 2 == 0) t1 = {a, b, cc}, t2 = {a, cc, d};
      else t1 = {a, b, d}, t2 = {b, cc, d};
      orient_ccw(m, t1);
      orient_ccw(m, t2);
      m.triangles.push_back(t1);
      m.triangles.push_back(t2);
    }
  m.boundary = boundary_of(m.triangles);
}

// A U-shaped strip of width w (three rows of cells) around a centreline: a left arm from
// (−g, L) down to (−g, 0), a half circle of radius g below the origin, a right arm up to
// (g, L); stations about hs apart. The gap between the arms at rest is 2g − w.
inline Body u_strip(double g, double w, double L, double hs) {
  Body m;
  std::vector<std::array<double, 4>> st;  // centreline x, y and unit normal (pointing outward-left)
  std::vector<int> part;                  // 0 left arm, 1 right arm, 2 the bend
  const int na = std::max(2, static_cast<int>(std::round(L / hs)));
  for (int k = 0; k < na; ++k) st.push_back({-g, L - L * k / na, -1, 0}), part.push_back(0);
  const int nc = std::max(4, static_cast<int>(std::round(M_PI * g / hs)));
  for (int k = 0; k < nc; ++k) {
    const double a = M_PI + M_PI * k / nc;
    st.push_back({g * std::cos(a), g * std::sin(a), std::cos(a), std::sin(a)});
    part.push_back(k == 0 ? 0 : 2);
  }
  for (int k = 0; k <= na; ++k) st.push_back({g, L * k / na, 1, 0}), part.push_back(k == 0 ? 2 : 1);
  const double off[3] = {-w / 2, 0, w / 2};
  for (std::size_t k = 0; k < st.size(); ++k)
    for (double o : off) {
      m.x.push_back(st[k][0] + o * st[k][2]);
      m.y.push_back(st[k][1] + o * st[k][3]);
      m.radius.push_back(hs / 2);
      m.part.push_back(part[k]);
    }
  for (std::int32_t k = 0; k + 1 < static_cast<std::int32_t>(st.size()); ++k)
    for (std::int32_t r = 0; r < 2; ++r) {
      const std::int32_t a = 3 * k + r, b = a + 1, c = a + 4, d = a + 3;
      std::array<std::int32_t, 3> t1{a, b, c}, t2{a, c, d};
      orient_ccw(m, t1);
      orient_ccw(m, t2);
      m.triangles.push_back(t1);
      m.triangles.push_back(t2);
    }
  m.boundary = boundary_of(m.triangles);
  return m;
}

// Presses the arms together: cells above y0 move toward x = 0 by k·(y − y0).
inline void press(Body& m, double y0, double k) {
  for (int i = 0; i < m.size(); ++i)
    if (m.y[i] > y0) m.x[i] -= (m.x[i] > 0 ? 1 : -1) * k * (m.y[i] - y0);
}

inline bool point_in_triangle(double px, double py, double ax, double ay, double bx, double by, double cx, double cy) {
  const double d1 = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  const double d2 = (cx - bx) * (py - by) - (cy - by) * (px - bx);
  const double d3 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx);
  const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  if (area > 0) return d1 >= 0 && d2 >= 0 && d3 >= 0;
  if (area < 0) return d1 <= 0 && d2 <= 0 && d3 <= 0;
  return false;
}

inline double segment_distance(double px, double py, double ax, double ay, double bx, double by, double& t) {
  const double ex = bx - ax, ey = by - ay, len2 = ex * ex + ey * ey;
  t = len2 > 0 ? std::clamp(((px - ax) * ex + (py - ay) * ey) / len2, 0.0, 1.0) : 0.0;
  const double dx = ax + t * ex - px, dy = ay + t * ey - py;
  return std::sqrt(dx * dx + dy * dy);
}

// The reference: every boundary cell against every triangle and boundary edge, O(n²), with
// the rules of collision.h (adjacency through triangles; inside → closest edge of the
// penetrated component; else closest edge within tolerance).
struct Reference {
  std::int32_t vertex, a, b;
  bool inside;
  double distance;
};
inline std::vector<Reference> brute_force(const Body& m, const collision::Params& p) {
  const int n = m.size();
  std::vector<std::set<std::int32_t>> nb(n);
  for (const auto& t : m.triangles)
    for (std::int32_t u : t)
      for (std::int32_t w : t) nb[u].insert(w);  // includes u itself
  std::vector<int> comp(n, -1);
  for (int s = 0; s < n; ++s) {
    if (comp[s] >= 0) continue;
    std::vector<int> stack{s};
    comp[s] = s;
    while (!stack.empty()) {
      int u = stack.back();
      stack.pop_back();
      for (int w : nb[u])
        if (comp[w] < 0) comp[w] = s, stack.push_back(w);
    }
  }
  std::vector<char> on_boundary(n, 0);
  for (const auto& e : m.boundary) on_boundary[e[0]] = on_boundary[e[1]] = 1;
  auto adjacent = [&](int v, int u) { return nb[v].count(u) > 0 || u == v; };
  std::vector<Reference> out;
  for (int v = 0; v < n; ++v) {
    if (!on_boundary[v]) continue;
    const double tol = p.tolerance + p.radius_factor * m.radius[v];
    int inside_comp = -1;
    for (const auto& t : m.triangles) {
      if (adjacent(v, t[0]) || adjacent(v, t[1]) || adjacent(v, t[2])) continue;
      if (point_in_triangle(m.x[v], m.y[v], m.x[t[0]], m.y[t[0]], m.x[t[1]], m.y[t[1]], m.x[t[2]], m.y[t[2]])) {
        inside_comp = comp[t[0]];
        break;
      }
    }
    double best = std::numeric_limits<double>::infinity();
    std::array<std::int32_t, 2> be{-1, -1};
    for (auto e : m.boundary) {
      e = {std::min(e[0], e[1]), std::max(e[0], e[1])};
      if (adjacent(v, e[0]) || adjacent(v, e[1])) continue;
      if (inside_comp >= 0 && comp[e[0]] != inside_comp) continue;
      double t;
      const double d = segment_distance(m.x[v], m.y[v], m.x[e[0]], m.y[e[0]], m.x[e[1]], m.y[e[1]], t);
      if (inside_comp < 0 && !(d < tol)) continue;
      if (d < best || (d == best && e < be)) best = d, be = e;
    }
    if (be[0] >= 0) out.push_back({v, be[0], be[1], inside_comp >= 0, best});
  }
  return out;
}

// Cells of one part inside a triangle wholly of other parts (all cells, not just the boundary).
inline int cross_part_penetrations(const Body& m) {
  int count = 0;
  for (int v = 0; v < m.size(); ++v)
    for (const auto& t : m.triangles)
      if (t[0] != v && t[1] != v && t[2] != v && m.part[t[0]] != m.part[v] && m.part[t[1]] != m.part[v] &&
          m.part[t[2]] != m.part[v] &&
          point_in_triangle(m.x[v], m.y[v], m.x[t[0]], m.y[t[0]], m.x[t[1]], m.y[t[1]], m.x[t[2]], m.y[t[2]])) {
        ++count;
        break;
      }
  return count;
}

}  // namespace sds::test
