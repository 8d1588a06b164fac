// Small hand-made complexes and assertions shared by the runtime tests.
#pragma once

#include "complex/complex.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace sds::test {

inline std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (auto& l : lines) s += l + "\n";
  return s;
}

inline void require_valid(const Complex& k) {
  auto v = k.validate();
  INFO(joined(v));
  REQUIRE(v.empty());
}

// Some violation contains `text`.
inline bool reports(const Complex& k, const std::string& text) {
  for (auto& l : k.validate())
    if (l.find(text) != std::string::npos) return true;
  return false;
}

// A regular n-gon of radius 1 around cell 0 at the origin; ring cells 1..n counter-clockwise
// from angle `start`, triangles (0, i, i+1).
inline Complex fan(int n, double start = 0) {
  Complex k(2);
  k.add_cell(Eigen::Vector2d(0, 0), 0.5);
  for (int i = 0; i < n; ++i) {
    double a = start + 2 * M_PI * i / n;
    k.add_cell(Eigen::Vector2d(std::cos(a), std::sin(a)), 0.5);
  }
  for (int i = 1; i <= n; ++i) k.add_triangle(0, i, i % n + 1);
  return k;
}

// The set of triangles as sorted cell triples (orientation checked by validate()).
inline std::set<std::vector<CellIndex>> triangles(const Complex& k) {
  std::set<std::vector<CellIndex>> out;
  for (SimplexIndex s : k.simplices()) {
    std::vector<CellIndex> t(k.simplex(s).begin(), k.simplex(s).begin() + 3);
    std::sort(t.begin(), t.end());
    out.insert(t);
  }
  return out;
}

inline bool has_triangle(const Complex& k, CellIndex a, CellIndex b, CellIndex c) {
  std::vector<CellIndex> t{a, b, c};
  std::sort(t.begin(), t.end());
  return triangles(k).count(t) != 0;
}

inline std::vector<CellIndex> cells_of(std::initializer_list<CellIndex> l) {
  std::vector<CellIndex> v(l);
  std::sort(v.begin(), v.end());
  return v;
}

// The triangle of c's star that dir points into, as (p, q) (counter-clockwise from c->p,
// before c->q); false if none (dir points out of the organism).
inline bool sector(const Complex& k, CellIndex c, const Eigen::Vector2d& dir, CellIndex& p, CellIndex& q) {
  for (SimplexIndex s : k.incident(c)) {
    const Simplex& t = k.simplex(s);
    int i = t[0] == c ? 0 : t[1] == c ? 1 : 2;
    Eigen::Vector2d u = k.pos2(t[(i + 1) % 3]) - k.pos2(c), v = k.pos2(t[(i + 2) % 3]) - k.pos2(c);
    if (u.x() * dir.y() - u.y() * dir.x() >= 0 && dir.x() * v.y() - dir.y() * v.x() > 0) {
      p = t[(i + 1) % 3], q = t[(i + 2) % 3];
      return true;
    }
  }
  return false;
}

}  // namespace sds::test
