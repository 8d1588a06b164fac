// Small combinatorial helpers shared by the 3D operations (orientation bookkeeping of
// tetrahedra, faces by their cells). Internal to sds_topology3d.
#pragma once

#include "complex/complex.h"
#include "topology/heavy_validation.h"
#include "topology3d/topology3d.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace sds::topo3d::detail {

using Tri = std::array<CellIndex, 3>;

inline Eigen::Vector3d pos(const Complex& k, CellIndex c) {
  return Eigen::Map<const Eigen::Vector3d>(k.position_data(c));
}

inline int slot_of(const Simplex& t, CellIndex c) {
  for (int i = 0; i < 4; ++i)
    if (t[i] == c) return i;
  return -1;
}

inline bool contains(const Simplex& t, CellIndex c) { return slot_of(t, c) >= 0; }

// The face of t opposite c, oriented outward from c (so (c, face...) is an even permutation of t).
inline Tri opposite_face(const Simplex& t, CellIndex c) {
  switch (slot_of(t, c)) {
    case 0: return {t[1], t[2], t[3]};
    case 1: return {t[0], t[3], t[2]};
    case 2: return {t[3], t[0], t[1]};
    case 3: return {t[2], t[1], t[0]};
  }
  return {kNone, kNone, kNone};
}

// x, y such that (a, b, x, y) is an even permutation of t (a, b in t).
inline void complete_even(const Simplex& t, CellIndex a, CellIndex b, CellIndex& x, CellIndex& y) {
  int p[4];
  p[0] = slot_of(t, a);
  p[1] = slot_of(t, b);
  int m = 2;
  for (int i = 0; i < 4; ++i)
    if (i != p[0] && i != p[1]) p[m++] = i;
  int inversions = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) inversions += p[i] > p[j];
  x = t[p[2]];
  y = t[p[3]];
  if (inversions % 2) std::swap(x, y);
}

// The (up to two) live tetrahedra containing cells a, b, c; returns how many (3 = corrupt).
inline int tets_with_face(const Complex& k, CellIndex a, CellIndex b, CellIndex c, SimplexIndex out[2]) {
  int n = 0;
  for (SimplexIndex s : k.incident(a)) {
    const Simplex& t = k.simplex(s);
    if (contains(t, b) && contains(t, c)) {
      if (n < 2) out[n] = s;
      ++n;
    }
  }
  return n;
}

inline bool well_shaped(const Complex& k, const Simplex& t) {
  return topo3d::well_shaped(pos(k, t[0]), pos(k, t[1]), pos(k, t[2]), pos(k, t[3]));
}

// Removes `removed`, adds `added`, and checks the links of `check` (and that none dangles). On a
// violation the change is undone and false returned. The caller has already checked volumes.
bool transact(Complex& k, const std::vector<SimplexIndex>& removed, const std::vector<Simplex>& added,
              const std::vector<CellIndex>& check);

// Throws std::logic_error when SDS_HEAVY_VALIDATION is on and the complex is invalid (the
// check is dimension-generic; it lives with the 2D operations).
using topo2d::heavy_validate;

}  // namespace sds::topo3d::detail
