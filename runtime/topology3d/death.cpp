// Cell death in 3D (the seed's Figure 27): flips bring an internal cell down to four neighbours,
// then its four tetrahedra merge into one; boundary cells lose their star; edge collapse under
// the link condition is the fallback for both.
#include "topology3d/detail.h"
#include "topology3d/topology3d.h"

#include <algorithm>
#include <tuple>

namespace sds::topo3d {
namespace {

using detail::pos;

// Neighbours of c nearest first (ties by index): the order flips and collapses are tried in.
void neighbours_by_distance(const Complex& k, CellIndex c, std::vector<CellIndex>& out) {
  out = k.neighbours(c);
  const Eigen::Vector3d pc = pos(k, c);
  std::sort(out.begin(), out.end(), [&](CellIndex a, CellIndex b) {
    return std::make_tuple((pos(k, a) - pc).squaredNorm(), a) < std::make_tuple((pos(k, b) - pc).squaredNorm(), b);
  });
}

// Flips edges away from c until it has four neighbours: a 3-2 flip on an edge (c, x) with three
// tetrahedra around it removes x from c's neighbours; a 2-3 flip on a face (c, x, y) takes one
// tetrahedron from around edge (c, x), bringing it towards three.
bool reduce_to_four(Complex& k, CellIndex c) {
  thread_local std::vector<CellIndex> nbrs, ring;
  thread_local std::vector<SimplexIndex> tets;
  thread_local std::vector<std::pair<std::size_t, CellIndex>> by_ring;
  for (int guard = 0; guard < 256 && k.valence(c) > 4; ++guard) {
    neighbours_by_distance(k, c, nbrs);
    bool progressed = false;
    for (CellIndex x : nbrs)
      if (flip32(k, c, x)) {
        progressed = true;
        break;
      }
    if (progressed) continue;
    by_ring.clear();
    for (CellIndex x : nbrs) {
      bool closed;
      if (edge_ring(k, c, x, ring, tets, closed) && closed) by_ring.emplace_back(ring.size(), x);
    }
    std::stable_sort(by_ring.begin(), by_ring.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [size, x] : by_ring) {
      bool closed;
      if (!edge_ring(k, c, x, ring, tets, closed)) continue;
      for (CellIndex y : ring)
        if (flip23(k, c, x, y)) {
          progressed = true;
          break;
        }
      if (progressed) break;
    }
    if (!progressed) return false;
  }
  return k.valence(c) == 4 && k.incident(c).size() == 4;
}

// The 4-1 flip: c's four tetrahedra become the one of its neighbours.
bool remove_41(Complex& k, CellIndex c) {
  if (k.incident(c).size() != 4 || k.valence(c) != 4) return false;
  const SimplexIndex first = k.incident(c)[0];
  Simplex merged = k.simplex(first);
  CellIndex other = kNone;
  for (CellIndex n : k.neighbours(c))
    if (!detail::contains(merged, n)) other = n;
  if (other == kNone) return false;
  merged[detail::slot_of(merged, c)] = other;  // same slot: the orientation is kept
  if (!detail::well_shaped(k, merged)) return false;
  std::vector<SimplexIndex> star = k.incident(c);
  for (SimplexIndex s : star) k.remove_simplex(s);
  k.add_simplex(merged);
  k.remove_cell(c);
  return true;
}

// Edge collapse of c into x: tetrahedra on edge cx vanish, the others take x for c. Checked on
// the result (every touched link a sphere or disk: the link condition) and undone if it fails.
bool collapse(Complex& k, CellIndex c, CellIndex x) {
  thread_local std::vector<SimplexIndex> removed;
  thread_local std::vector<Simplex> added;
  thread_local std::vector<CellIndex> check;
  removed.clear();
  added.clear();
  for (SimplexIndex s : k.incident(c)) {
    removed.push_back(s);
    Simplex t = k.simplex(s);
    if (detail::contains(t, x)) continue;
    t[detail::slot_of(t, c)] = x;
    if (!detail::well_shaped(k, t)) return false;
    added.push_back(t);
  }
  check = k.neighbours(c);
  if (!detail::transact(k, removed, added, check)) return false;
  k.remove_cell(c);
  return true;
}

bool collapse_into_some_neighbour(Complex& k, CellIndex c, bool boundary) {
  thread_local std::vector<CellIndex> nbrs;
  neighbours_by_distance(k, c, nbrs);
  if (boundary)  // along the boundary first: the surface keeps its shape best
    std::stable_partition(nbrs.begin(), nbrs.end(), [&](CellIndex n) { return on_boundary(k, n); });
  for (CellIndex x : nbrs)
    if (collapse(k, c, x)) return true;
  return false;
}

// A boundary cell's star is removed outright when every neighbour's link stays a disk.
bool remove_star(Complex& k, CellIndex c) {
  thread_local std::vector<SimplexIndex> removed;
  thread_local std::vector<Simplex> none;
  thread_local std::vector<CellIndex> check;
  removed = k.incident(c);
  check = k.neighbours(c);
  if (!detail::transact(k, removed, none, check)) return false;
  k.remove_cell(c);
  return true;
}

}  // namespace

bool kill(Complex& k, CellIndex c) {
  if (!k.alive(c)) return false;
  if (k.incident(c).empty()) {  // a lone cell
    k.remove_cell(c);
    return true;
  }
  bool ok = false;
  switch (k.link_shape_3d(c)) {
    case Complex::LinkShape::Sphere:
      ok = (reduce_to_four(k, c) && remove_41(k, c)) || collapse_into_some_neighbour(k, c, false);
      break;
    case Complex::LinkShape::Disk:
      // Collapse first: the organism keeps its volume and shape (removing the star would cut a
      // dent, and repeated boundary deaths would erode the organism into a sheet).
      ok = collapse_into_some_neighbour(k, c, true) || remove_star(k, c);
      break;
    case Complex::LinkShape::Invalid: break;
  }
  if (ok) detail::heavy_validate(k, "kill");
  return ok;
}

}  // namespace sds::topo3d
