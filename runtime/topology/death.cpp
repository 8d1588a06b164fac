// Cell death in 2D (Figure 26): successive edge removal by flips, then the cell leaves.
#include "topology/topology2d.h"

#include "topology/heavy_validation.h"

#include <algorithm>
#include <iterator>

namespace sds::topo2d {
namespace {

// Shape quality of a triangle in [0, 1]: 4·sqrt(3)·area / sum of squared edges (1 = equilateral).
double quality(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  Eigen::Vector2d u = b - a, v = c - a;
  double area = 0.5 * (u.x() * v.y() - u.y() * v.x());
  double s = u.squaredNorm() + v.squaredNorm() + (c - b).squaredNorm();
  return s > 0 ? 6.928203230275509 * area / s : 0;
}

// Removes one edge of c by flipping it, choosing the valid flip whose new triangles are best
// shaped. `only` restricts the candidates (used for boundary cells).
template <class Pred>
bool remove_one_edge(Complex& k, CellIndex c, const std::vector<CellIndex>& ring, bool closed, Pred allowed) {
  const int n = int(ring.size());
  int best = -1;
  double best_q = -1;
  for (int j = closed ? 0 : 1; j < (closed ? n : n - 1); ++j) {
    if (!allowed(ring[j]) || !can_flip(k, c, ring[j])) continue;
    const Eigen::Vector2d p = k.pos2(ring[(j + n - 1) % n]), x = k.pos2(ring[j]), q = k.pos2(ring[(j + 1) % n]);
    double qual = std::min(quality(k.pos2(c), p, q), quality(p, x, q));
    if (qual > best_q) best_q = qual, best = j;
  }
  return best >= 0 && flip(k, c, ring[best]);
}

bool star_well_shaped(const Complex& k, CellIndex c) {
  for (SimplexIndex s : k.incident(c)) {
    const Simplex& t = k.simplex(s);
    if (!well_shaped(k.pos2(t[0]), k.pos2(t[1]), k.pos2(t[2]))) return false;
  }
  return true;
}

// When no edge of the dying cell can flip (e.g. it sits at the centre of a regular square),
// it moves within its star to just past the diagonal that would replace the edge c-ring[j],
// which makes that flip valid. A dying cell has no position worth keeping.
bool nudge_to_flip(Complex& k, CellIndex c, const std::vector<CellIndex>& ring) {
  const int n = int(ring.size());
  const Eigen::Vector2d old = k.pos2(c);
  for (int j = 0; j < n; ++j) {
    Eigen::Vector2d mid = 0.5 * (k.pos2(ring[(j + n - 1) % n]) + k.pos2(ring[(j + 1) % n]));
    Eigen::Vector2d target = mid + 0.1 * (mid - k.pos2(ring[j]));
    for (double t : {1.0, 0.75, 0.5}) {
      k.pos2(c) = old + t * (target - old);
      if (star_well_shaped(k, c) && flip(k, c, ring[j])) return true;
    }
  }
  k.pos2(c) = old;
  return false;
}

bool kill_internal(Complex& k, CellIndex c) {
  std::vector<CellIndex> ring;
  bool closed;
  while (k.link_2d(c, ring, closed) && closed && ring.size() > 3)
    if (!remove_one_edge(k, c, ring, closed, [](CellIndex) { return true; }) && !nudge_to_flip(k, c, ring))
      return false;
  if (!closed || ring.size() != 3) return false;
  // Valence 3: c sits inside triangle ring[0..2]; it must not exist already.
  CellIndex face[3] = {ring[0], ring[1], ring[2]};
  if (!k.simplices_containing(face, 3).empty()) return false;
  if (!well_shaped(k.pos2(ring[0]), k.pos2(ring[1]), k.pos2(ring[2]))) return false;
  std::vector<SimplexIndex> star = k.incident(c);
  for (SimplexIndex s : star) k.remove_simplex(s);
  k.remove_cell(c);
  k.add_triangle(ring[0], ring[1], ring[2]);
  return true;
}

// Boundary fallback: c leaves by merging into its boundary neighbour x (an edge collapse along
// the boundary edge c-x): the triangle on c-x goes, c is replaced by x in the others. Allowed when
// c and x share no neighbour but the apex of that triangle (the link condition, which keeps
// every link a single path or cycle) and every changed triangle stays well shaped.
bool collapse_into(Complex& k, CellIndex c, CellIndex x) {
  CellIndex edge[2] = {c, x};
  auto shared = k.simplices_containing(edge, 2);
  if (shared.size() != 1) return false;
  std::vector<CellIndex> nc = k.neighbours(c), nx = k.neighbours(x), common;
  std::set_intersection(nc.begin(), nc.end(), nx.begin(), nx.end(), std::back_inserter(common));
  if (common.size() != 1) return false;
  std::vector<Simplex> moved;
  for (SimplexIndex s : k.incident(c)) {
    if (s == shared[0]) continue;
    Simplex t = k.simplex(s);
    for (int i = 0; i < 3; ++i)
      if (t[i] == c) t[i] = x;
    if (!well_shaped(k.pos2(t[0]), k.pos2(t[1]), k.pos2(t[2]))) return false;
    moved.push_back(t);
  }
  if (moved.empty() && k.incident(x).size() < 2) return false;  // x would dangle
  std::vector<SimplexIndex> star = k.incident(c);
  for (SimplexIndex s : star) k.remove_simplex(s);
  k.remove_cell(c);
  for (const Simplex& t : moved) k.add_simplex(t);
  return true;
}

bool remove_star(Complex& k, CellIndex c);

bool kill_boundary(Complex& k, CellIndex c) {
  std::vector<CellIndex> ring;
  bool closed;
  if (!k.link_2d(c, ring, closed) || closed) return false;
  const CellIndex first = ring.front(), last = ring.back();
  if (remove_star(k, c)) return true;
  return k.alive(c) && (collapse_into(k, c, first) || collapse_into(k, c, last));
}

bool remove_star(Complex& k, CellIndex c) {
  std::vector<CellIndex> ring;
  bool closed;
  // Neighbours strictly inside the link path become boundary cells: one already on the
  // boundary would be pinched (its link two paths), so flip those edges away first.
  for (;;) {
    if (!k.link_2d(c, ring, closed) || closed) return false;
    bool pinch = false;
    for (std::size_t j = 1; j + 1 < ring.size(); ++j) pinch |= k.on_boundary(ring[j]);
    if (!pinch) break;
    if (!remove_one_edge(k, c, ring, closed, [&](CellIndex x) { return k.on_boundary(x); })) return false;
  }
  // The path's ends keep a triangle (else they would dangle).
  if (k.incident(ring.front()).size() < 2 || k.incident(ring.back()).size() < 2) return false;
  std::vector<SimplexIndex> star = k.incident(c);
  for (SimplexIndex s : star) k.remove_simplex(s);
  k.remove_cell(c);
  return true;
}

bool kill_any(Complex& k, CellIndex c) {
  if (!k.alive(c)) return false;
  if (k.cell_count() == 1) {  // the last cell of a single-cell organism
    k.remove_cell(c);
    return true;
  }
  std::vector<CellIndex> ring;
  bool closed;
  if (!k.link_2d(c, ring, closed)) return false;
  return closed ? kill_internal(k, c) : kill_boundary(k, c);
}

}  // namespace

bool kill(Complex& k, CellIndex c) {
  bool ok = kill_any(k, c);
  heavy_validate(k, "kill");
  return ok;
}

}  // namespace sds::topo2d
