// Shared helpers of the 3D topology tests: small hand-built complexes and invariant checks.
#pragma once

#include "complex/complex.h"

#include <catch2/catch.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sds::test3d {

inline std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < 10; ++i) s += v[i] + "\n";
  return s;
}

#define REQUIRE_VALID(k)                                     \
  do {                                                       \
    auto problems_ = (k).validate();                         \
    INFO(::sds::test3d::joined(problems_));                  \
    REQUIRE(problems_.empty());                              \
  } while (0)

inline CellIndex add(Complex& k, double x, double y, double z, double r = 0.5) {
  double p[3] = {x, y, z};
  return k.add_cell(p, r);
}

// Adds the tetrahedron with its vertices ordered for positive volume.
inline SimplexIndex add_tet(Complex& k, CellIndex a, CellIndex b, CellIndex c, CellIndex d) {
  Simplex s{a, b, c, d};
  if (k.signed_volume(s) < 0) std::swap(s[2], s[3]);
  return k.add_simplex(s);
}

// Two tetrahedra on the face (0,1,2): apexes 3 (above) and 4 (below), convex bipyramid.
inline Complex bipyramid() {
  Complex k(3);
  add(k, 1, 0, 0);
  add(k, -0.5, 0.87, 0);
  add(k, -0.5, -0.87, 0);
  add(k, 0, 0, 1);
  add(k, 0, 0, -1);
  add_tet(k, 0, 1, 2, 3);
  add_tet(k, 0, 1, 2, 4);
  return k;
}

// An octahedron around an interior centre cell 0: eight tetrahedra, cell 0's link a sphere.
inline Complex octahedron_star() {
  Complex k(3);
  add(k, 0, 0, 0);
  add(k, 1, 0, 0);   // 1
  add(k, 0, 1, 0);   // 2
  add(k, -1, 0, 0);  // 3
  add(k, 0, -1, 0);  // 4
  add(k, 0, 0, 1);   // 5
  add(k, 0, 0, -1);  // 6
  for (int i = 0; i < 4; ++i) {
    CellIndex a = 1 + i, b = 1 + (i + 1) % 4;
    add_tet(k, 0, a, b, 5);
    add_tet(k, 0, a, b, 6);
  }
  return k;
}

// Cells of the complex's boundary faces (faces in one tetrahedron), as outward triangles.
std::vector<std::array<CellIndex, 3>> boundary_faces(const Complex& k);

}  // namespace sds::test3d
