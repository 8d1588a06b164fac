// The two triangles on an edge, found through the incidence of one endpoint (no allocation).
// Internal to the topology library.
#pragma once

#include "complex/complex.h"

namespace sds::topo2d {

struct EdgeStar {
  SimplexIndex t1 = kNone, t2 = kNone;  // (a,b,c) and (b,a,d) in counter-clockwise order
  CellIndex c = kNone, d = kNone;
};

// The triangles (a,b,c) and (b,a,d) on edge ab; false if ab is not an interior edge (a
// boundary edge, no edge, or a non-manifold one).
inline bool edge_star(const Complex& k, CellIndex a, CellIndex b, EdgeStar& e) {
  e = EdgeStar{};
  if (!k.alive(a) || !k.alive(b) || a == b) return false;
  int found = 0;
  for (SimplexIndex s : k.incident(a)) {
    const Simplex& t = k.simplex(s);
    int i = t[0] == a ? 0 : t[1] == a ? 1 : 2;
    if (t[(i + 1) % 3] == b) {
      if (e.t1 != kNone) return false;
      e.t1 = s, e.c = t[(i + 2) % 3], ++found;
    } else if (t[(i + 2) % 3] == b) {
      if (e.t2 != kNone) return false;
      e.t2 = s, e.d = t[(i + 1) % 3], ++found;
    }
  }
  return found == 2 && e.t1 != kNone && e.t2 != kNone;
}

}  // namespace sds::topo2d
