// Bistellar flips (2-3, 3-2, 4-4), edge rings, repair of inverted tetrahedra, flip-based
// quality maintenance and movement by flips.
#include "topology3d/detail.h"
#include "topology3d/topology3d.h"

#include <algorithm>
#include <cmath>

namespace sds::topo3d {

using detail::complete_even;
using detail::contains;
using detail::pos;
using detail::Tri;

bool well_shaped(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& d) {
  Eigen::Vector3d u = b - a, v = c - a, w = d - a;
  double vol = u.cross(v).dot(w) / 6.0;
  double l2 = std::max({u.squaredNorm(), v.squaredNorm(), w.squaredNorm(), (c - b).squaredNorm(),
                        (d - b).squaredNorm(), (d - c).squaredNorm()});
  return std::isfinite(vol) && vol > kMinRelativeVolume * l2 * std::sqrt(l2);
}

namespace {

// The smallest n_i . n_j over pairs of outward unit face normals: the dihedral angle between
// faces i and j is pi - acos(n_i . n_j), so the smallest angle belongs to the smallest dot.
// -1 (angle 0) for an inverted or degenerate tetrahedron. No trigonometry: cheap to scan.
double min_normal_dot(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d) {
  if (!((b - a).cross(c - a).dot(d - a) > 0)) return -1;
  Eigen::Vector3d n[4] = {(c - b).cross(d - b), (d - a).cross(c - a), (b - a).cross(d - a), (c - a).cross(b - a)};
  for (auto& x : n) {
    double l = x.norm();
    if (!(l > 0)) return -1;
    x /= l;
  }
  double best = 1;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) best = std::min(best, n[i].dot(n[j]));
  return std::max(best, -1.0);
}

double min_normal_dot(const Complex& k, SimplexIndex s) {
  const Simplex& t = k.simplex(s);
  return min_normal_dot(pos(k, t[0]), pos(k, t[1]), pos(k, t[2]), pos(k, t[3]));
}

double angle_of_dot(double dot) { return M_PI - std::acos(std::clamp(dot, -1.0, 1.0)); }

// Whether flip f adds to the region: its tetrahedra's signed volume exceeds what it removes
// (a boundary edge removal or 2-2 flip gains or loses exactly the tetrahedron (a, b, x0,
// x(m-1)): gains at a concave bend). Judged by volumes, not by the faces' normals, so that it
// holds also when physics has turned the removed tetrahedra over.
bool gains_space(const Complex& k, const Flip& f) {
  double change = 0;
  for (int i = 0; i < f.n_added; ++i) change += k.signed_volume(f.added[i]);
  for (int i = 0; i < f.n_removed; ++i) change -= k.signed_volume(f.removed[i]);
  return change > 0;
}

}  // namespace

double min_dihedral(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d) {
  return angle_of_dot(min_normal_dot(a, b, c, d));
}

double min_dihedral(const Complex& k, SimplexIndex s) {
  const Simplex& t = k.simplex(s);
  return min_dihedral(pos(k, t[0]), pos(k, t[1]), pos(k, t[2]), pos(k, t[3]));
}

bool edge_ring(const Complex& k, CellIndex a, CellIndex b, std::vector<CellIndex>& ring,
               std::vector<SimplexIndex>& tets, bool& closed) {
  ring.clear();
  tets.clear();
  closed = false;
  if (!k.alive(a) || !k.alive(b) || a == b) return false;
  thread_local std::vector<std::pair<CellIndex, CellIndex>> arcs;
  thread_local std::vector<SimplexIndex> arc_tets;
  arcs.clear();
  arc_tets.clear();
  for (SimplexIndex s : k.incident(a)) {
    const Simplex& t = k.simplex(s);
    if (!contains(t, b)) continue;
    CellIndex x, y;
    complete_even(t, a, b, x, y);
    arcs.emplace_back(x, y);
    arc_tets.push_back(s);
  }
  const std::size_t m = arcs.size();
  if (m == 0) return false;
  // Start at an arc whose tail is no arc's head (a boundary edge), else at the first.
  std::size_t start = 0;
  for (std::size_t i = 0; i < m; ++i) {
    bool has_pred = false;
    for (std::size_t j = 0; j < m && !has_pred; ++j) has_pred = arcs[j].second == arcs[i].first;
    if (!has_pred) {
      start = i;
      break;
    }
  }
  std::size_t cur = start;
  ring.push_back(arcs[cur].first);
  for (std::size_t steps = 0; steps < m; ++steps) {
    tets.push_back(arc_tets[cur]);
    CellIndex head = arcs[cur].second;
    if (head == ring.front()) {
      closed = true;
      return steps + 1 == m;
    }
    if (std::find(ring.begin(), ring.end(), head) != ring.end()) return false;
    ring.push_back(head);
    std::size_t next = m;
    for (std::size_t j = 0; j < m; ++j)
      if (arcs[j].first == head) {
        if (next != m) return false;  // two arcs leave one vertex: not a manifold edge
        next = j;
      }
    if (next == m) return steps + 1 == m;  // the end of a boundary edge's path
    cur = next;
  }
  return false;
}

namespace {

bool all_well_shaped(const Complex& k, const Flip& f) {
  for (int i = 0; i < f.n_added; ++i)
    if (!detail::well_shaped(k, f.added[i])) return false;
  return true;
}

}  // namespace

bool plan_flip23(const Complex& k, CellIndex a, CellIndex b, CellIndex c, Flip& out) {
  if (!k.alive(a) || !k.alive(b) || !k.alive(c) || a == b || b == c || a == c) return false;
  SimplexIndex ts[2];
  if (detail::tets_with_face(k, a, b, c, ts) != 2) return false;
  auto apex = [&](const Simplex& t) {
    for (int i = 0; i < 4; ++i)
      if (t[i] != a && t[i] != b && t[i] != c) return t[i];
    return kNone;
  };
  const Simplex &t1 = k.simplex(ts[0]), &t2 = k.simplex(ts[1]);
  CellIndex d = apex(t1), e = apex(t2);
  if (d == e || k.adjacent(d, e)) return false;  // the new edge de would be a duplicate
  // (d, p, q, r) is even, so (q, p, r, d) = (A, B, C, d) is a positive ordering of t1.
  Tri f = detail::opposite_face(t1, d);
  CellIndex A = f[1], B = f[0], C = f[2];
  out = Flip{};
  out.removed[0] = ts[0];
  out.removed[1] = ts[1];
  out.n_removed = 2;
  out.added[0] = {A, B, e, d};
  out.added[1] = {e, B, C, d};
  out.added[2] = {A, e, C, d};
  out.n_added = 3;
  return all_well_shaped(k, out);
}

bool plan_flip32(const Complex& k, CellIndex a, CellIndex b, Flip& out) {
  thread_local std::vector<CellIndex> ring;
  thread_local std::vector<SimplexIndex> tets;
  bool closed;
  if (!edge_ring(k, a, b, ring, tets, closed) || !closed || ring.size() != 3) return false;
  SimplexIndex none[2];
  if (detail::tets_with_face(k, ring[0], ring[1], ring[2], none) != 0) return false;  // face exists
  out = Flip{};
  for (int i = 0; i < 3; ++i) out.removed[i] = tets[i];
  out.n_removed = 3;
  out.added[0] = {ring[0], ring[2], ring[1], a};
  out.added[1] = {ring[0], ring[1], ring[2], b};
  out.n_added = 2;
  return all_well_shaped(k, out);
}

bool plan_flip44(const Complex& k, CellIndex a, CellIndex b, CellIndex x, Flip& out) {
  thread_local std::vector<CellIndex> ring;
  thread_local std::vector<SimplexIndex> tets;
  bool closed;
  if (!edge_ring(k, a, b, ring, tets, closed) || !closed || ring.size() != 4) return false;
  int r = int(std::find(ring.begin(), ring.end(), x) - ring.begin());
  if (r == 4) return false;
  CellIndex x0 = ring[r], x1 = ring[(r + 1) % 4], x2 = ring[(r + 2) % 4], x3 = ring[(r + 3) % 4];
  if (k.adjacent(x0, x2)) return false;
  out = Flip{};
  for (int i = 0; i < 4; ++i) out.removed[i] = tets[i];
  out.n_removed = 4;
  out.added[0] = {a, x2, x0, x1};
  out.added[1] = {x2, b, x0, x1};
  out.added[2] = {a, x2, x3, x0};
  out.added[3] = {x2, b, x3, x0};
  out.n_added = 4;
  return all_well_shaped(k, out);
}

bool plan_flip22(const Complex& k, CellIndex a, CellIndex b, Flip& out, Space* space) {
  thread_local std::vector<CellIndex> ring;
  thread_local std::vector<SimplexIndex> tets;
  bool closed;
  if (!edge_ring(k, a, b, ring, tets, closed) || closed || ring.size() != 3) return false;
  const CellIndex x0 = ring[0], x1 = ring[1], x2 = ring[2];
  if (k.adjacent(x0, x2)) return false;
  const Eigen::Vector3d pa = pos(k, a), pb = pos(k, b), p1 = pos(k, x1);
  auto outward = [&](CellIndex x) {
    Eigen::Vector3d n = (pb - pa).cross(pos(k, x) - pa);
    return Eigen::Vector3d(n.dot(p1 - pa) > 0 ? -n : n);
  };
  Eigen::Vector3d n0 = outward(x0), n2 = outward(x2);
  if (!(n0.dot(n2) > std::cos(kMaxBoundaryFlipDeg * M_PI / 180) * n0.norm() * n2.norm())) return false;
  out = Flip{};
  out.removed[0] = tets[0];
  out.removed[1] = tets[1];
  out.n_removed = 2;
  out.added[0] = {a, x2, x0, x1};
  out.added[1] = {x2, b, x0, x1};
  out.n_added = 2;
  if (!all_well_shaped(k, out)) return false;
  // With `space`, a flip that takes in the sliver (a, b, x0, x2) only when it holds no cell.
  return !(space && gains_space(k, out) && space->occupied({a, b, x0, x2}));
}

namespace {

// plan_edge_removal on the ring edge_ring() gave for ab.
bool plan_edge_removal(const Complex& k, CellIndex a, CellIndex b, const std::vector<CellIndex>& ring,
                       const std::vector<SimplexIndex>& tets, bool closed, Flip& out, double max_boundary_deg,
                       Space* space) {
  const int m = int(ring.size());
  if (m < 3 || m > kMaxEdgeRing) return false;
  if (!closed) {
    // The boundary faces (a, b, x0) and (a, b, x(m-1)) become (a, x0, x(m-1)) and (b, ...): only
    // when their outward normals are within max_boundary_deg, and x0 x(m-1) is a new edge.
    if (k.adjacent(ring[0], ring[m - 1])) return false;
    if (max_boundary_deg < 180) {
      const Eigen::Vector3d pa = pos(k, a), pb = pos(k, b);
      // Face (a, b, x) points away from the other ring cell of its tetrahedron.
      auto outward = [&](CellIndex x, CellIndex inner) {
        Eigen::Vector3d n = (pb - pa).cross(pos(k, x) - pa);
        return Eigen::Vector3d(n.dot(pos(k, inner) - pa) > 0 ? -n : n);
      };
      const Eigen::Vector3d n0 = outward(ring[0], ring[1]), n1 = outward(ring[m - 1], ring[m - 2]);
      if (!(n0.dot(n1) > std::cos(max_boundary_deg * M_PI / 180) * n0.norm() * n1.norm())) return false;
    }
  }
  if (closed && m == 3) {
    SimplexIndex none[2];
    if (detail::tets_with_face(k, ring[0], ring[1], ring[2], none) != 0) return false;  // face exists
  }
  constexpr double kInvalid = -3;  // below any min_normal_dot
  // Diagonals (non-consecutive ring pairs) that are already edges elsewhere may not be used;
  // looked up only for triangles whose tetrahedra are well shaped (-1: not yet looked up).
  signed char existing[kMaxEdgeRing][kMaxEdgeRing];
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) existing[i][j] = j < i + 2 || (i == 0 && j == m - 1) ? 0 : -1;
  auto is_edge = [&](int i, int j) {
    if (existing[i][j] < 0) existing[i][j] = k.adjacent(ring[i], ring[j]) ? 1 : 0;
    return existing[i][j] == 1;
  };
  Eigen::Vector3d p[kMaxEdgeRing];
  for (int i = 0; i < m; ++i) p[i] = pos(k, ring[i]);
  const Eigen::Vector3d pa = pos(k, a), pb = pos(k, b);
  // Quality of triangle (i, j, l), i < j < l: its tetrahedra with a and with b.
  auto triangle = [&](int i, int j, int l) {
    if (!well_shaped(p[i], p[l], p[j], pa) || !well_shaped(p[i], p[j], p[l], pb)) return kInvalid;
    if (is_edge(i, j) || is_edge(j, l) || is_edge(i, l)) return kInvalid;
    return std::min(min_normal_dot(p[i], p[l], p[j], pa), min_normal_dot(p[i], p[j], p[l], pb));
  };
  // best[i][j]: the best worst quality over triangulations of the sub-polygon i..j (j > i + 1),
  // apex[i][j] the third corner of the triangle on its side (i, j).
  double best[kMaxEdgeRing][kMaxEdgeRing];
  int apex[kMaxEdgeRing][kMaxEdgeRing];
  for (int i = 0; i + 1 < m; ++i) best[i][i + 1] = 2;  // a side: no triangle, no constraint
  for (int len = 2; len < m; ++len)
    for (int i = 0; i + len < m; ++i) {
      const int j = i + len;
      best[i][j] = kInvalid;
      apex[i][j] = -1;
      for (int l = i + 1; l < j; ++l) {
        if (best[i][l] <= kInvalid || best[l][j] <= kInvalid) continue;
        const double q = std::min({best[i][l], best[l][j], triangle(i, l, j)});
        if (q > best[i][j]) best[i][j] = q, apex[i][j] = l;
      }
    }
  if (!(best[0][m - 1] > kInvalid)) return false;
  out = Flip{};
  for (std::size_t i = 0; i < tets.size(); ++i) out.removed[i] = tets[i];
  out.n_removed = int(tets.size());
  int stack[2 * kMaxEdgeRing][2], top = 0;
  stack[top][0] = 0, stack[top][1] = m - 1, ++top;
  while (top > 0) {
    --top;
    const int i = stack[top][0], j = stack[top][1];
    if (j < i + 2) continue;
    const int l = apex[i][j];
    out.added[out.n_added++] = {ring[i], ring[j], ring[l], a};
    out.added[out.n_added++] = {ring[i], ring[l], ring[j], b};
    stack[top][0] = i, stack[top][1] = l, ++top;
    stack[top][0] = l, stack[top][1] = j, ++top;
  }
  // With `space`, an open ring's removal that takes in (a, b, x0, x(m-1)) only when it holds no cell.
  return closed || !(space && gains_space(k, out) && space->occupied({a, b, ring[0], ring[m - 1]}));
}

}  // namespace

bool plan_edge_removal(const Complex& k, CellIndex a, CellIndex b, Flip& out, double max_boundary_deg, Space* space) {
  thread_local std::vector<CellIndex> ring;
  thread_local std::vector<SimplexIndex> tets;
  bool closed;
  if (!edge_ring(k, a, b, ring, tets, closed)) return false;
  return plan_edge_removal(k, a, b, ring, tets, closed, out, max_boundary_deg, space);
}

void apply(Complex& k, const Flip& f) {
  for (int i = 0; i < f.n_removed; ++i) k.remove_simplex(f.removed[i]);
  for (int i = 0; i < f.n_added; ++i) k.add_simplex(f.added[i]);
  detail::heavy_validate(k, "flip");
}

bool flip23(Complex& k, CellIndex a, CellIndex b, CellIndex c) {
  Flip f;
  if (!plan_flip23(k, a, b, c, f)) return false;
  apply(k, f);
  return true;
}

bool flip32(Complex& k, CellIndex a, CellIndex b) {
  Flip f;
  if (!plan_flip32(k, a, b, f)) return false;
  apply(k, f);
  return true;
}

bool flip22(Complex& k, CellIndex a, CellIndex b) {
  Flip f;
  if (!plan_flip22(k, a, b, f)) return false;
  apply(k, f);
  return true;
}

bool flip44(Complex& k, CellIndex a, CellIndex b, CellIndex x) {
  Flip f;
  if (!plan_flip44(k, a, b, x, f)) return false;
  apply(k, f);
  return true;
}

namespace {

constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

// Every flip that removes tetrahedron s: 2-3 on its faces; 3-2, 4-4, 2-2 and edge removal
// (interior rings of 5 to kMaxEdgeRing) on its edges. Calls visit(flip) for each valid one;
// stops when visit returns true. With `space`, no boundary flip takes in space holding a cell.
template <class Visit>
bool for_each_flip_of(const Complex& k, SimplexIndex s, Space* space, Visit&& visit) {
  const Simplex t = k.simplex(s);
  Flip f;
  for (int skip = 0; skip < 4; ++skip) {
    CellIndex v[3];
    int m = 0;
    for (int i = 0; i < 4; ++i)
      if (i != skip) v[m++] = t[i];
    if (plan_flip23(k, v[0], v[1], v[2], f) && visit(f)) return true;
  }
  thread_local std::vector<CellIndex> ring;
  thread_local std::vector<SimplexIndex> tets;
  for (const auto& e : kEdges) {
    CellIndex a = t[e[0]], b = t[e[1]];
    bool closed;
    if (!edge_ring(k, a, b, ring, tets, closed)) continue;
    if (!closed) {
      if (ring.size() == 3 && plan_flip22(k, a, b, f, space) && visit(f)) return true;
      continue;
    }
    if (ring.size() == 3 && plan_flip32(k, a, b, f) && visit(f)) return true;
    if (ring.size() == 4) {
      CellIndex r0 = ring[0], r1 = ring[1];
      if (plan_flip44(k, a, b, r0, f) && visit(f)) return true;
      if (plan_flip44(k, a, b, r1, f) && visit(f)) return true;
    }
    // (a closed ring: the region keeps its shape, nothing to ask)
    if (ring.size() >= 5 && plan_edge_removal(k, a, b, ring, tets, closed, f, kMaxBoundaryFlipDeg, nullptr) && visit(f))
      return true;
  }
  return false;
}

// Quality in dot space (min_normal_dot: higher is better, monotone in the smallest dihedral).
double flip_quality_removed(const Complex& k, const Flip& f) {
  double q = 1;
  for (int i = 0; i < f.n_removed; ++i) q = std::min(q, min_normal_dot(k, f.removed[i]));
  return q;
}

double flip_quality_added(const Complex& k, const Flip& f) {
  double q = 1;
  for (int i = 0; i < f.n_added; ++i) {
    const Simplex& t = f.added[i];
    q = std::min(q, min_normal_dot(pos(k, t[0]), pos(k, t[1]), pos(k, t[2]), pos(k, t[3])));
  }
  return q;
}

// A bad tetrahedron s on the surface (one or two of its faces on the boundary) is removed, its
// other faces becoming boundary: a cell physics pushed out through the surface joins it, a
// ridge pushed in becomes a valley. Only when every new boundary face faces outward, judged by
// the surface normal around s (its corners' other boundary faces, whose tetrahedra are
// positive); with one boundary face F, also only when the cell opposite F lies outside it; and
// when every link stays a sphere or disk (no cell dangles).
bool remove_surface_tet(Complex& k, SimplexIndex s) {
  const Simplex t = k.simplex(s);
  bool boundary[4];
  int boundary_faces = 0;
  for (int skip = 0; skip < 4; ++skip) {
    const Tri f = detail::opposite_face(t, t[skip]);
    SimplexIndex ts[2];
    boundary[skip] = detail::tets_with_face(k, f[0], f[1], f[2], ts) == 1;
    boundary_faces += boundary[skip];
  }
  if (boundary_faces == 0 || boundary_faces > 2) return false;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (CellIndex c : t) {
    for (SimplexIndex u : k.incident(c)) {
      if (u == s) continue;
      const Simplex& w = k.simplex(u);
      for (int skip = 0; skip < 4; ++skip) {
        if (w[skip] == c) continue;
        const Tri g = detail::opposite_face(w, w[skip]);
        SimplexIndex ts[2];
        if (detail::tets_with_face(k, g[0], g[1], g[2], ts) != 1) continue;
        normal += (pos(k, g[1]) - pos(k, g[0])).cross(pos(k, g[2]) - pos(k, g[0]));
      }
    }
  }
  if (!(normal.squaredNorm() > 0)) return false;
  if (boundary_faces == 1) {
    const int skip = int(std::find(boundary, boundary + 4, true) - boundary);
    const Tri f = detail::opposite_face(t, t[skip]);
    const Eigen::Vector3d centre = (pos(k, f[0]) + pos(k, f[1]) + pos(k, f[2])) / 3.0;
    if (!((pos(k, t[skip]) - centre).dot(normal) > 0)) return false;
  }
  // The new boundary faces, as the tetrahedra across them see them.
  for (int skip = 0; skip < 4; ++skip) {
    if (boundary[skip]) continue;
    const Tri f = detail::opposite_face(t, t[skip]);
    SimplexIndex ts[2];
    if (detail::tets_with_face(k, f[0], f[1], f[2], ts) != 2) return false;
    const Simplex& w = k.simplex(ts[0] == s ? ts[1] : ts[0]);
    CellIndex apex = kNone;
    for (CellIndex z : w)
      if (z != f[0] && z != f[1] && z != f[2]) apex = z;
    const Tri g = detail::opposite_face(w, apex);
    const Eigen::Vector3d n = (pos(k, g[1]) - pos(k, g[0])).cross(pos(k, g[2]) - pos(k, g[0]));
    if (!(n.dot(normal) > 0)) return false;
  }
  thread_local std::vector<SimplexIndex> removed;
  thread_local std::vector<Simplex> added;
  thread_local std::vector<CellIndex> check;
  removed.assign(1, s);
  added.clear();
  check.assign(t.begin(), t.end());
  if (!detail::transact(k, removed, added, check)) return false;
  detail::heavy_validate(k, "remove a surface tetrahedron");
  return true;
}

// An edge removal on a boundary edge of s whatever the surface's bend there (for a tetrahedron
// physics turned over, which has bent the surface already), except where it would take in
// space holding a cell.
bool surface_flip_of(const Complex& k, SimplexIndex s, Space& space, Flip& out) {
  const Simplex t = k.simplex(s);
  thread_local std::vector<CellIndex> ring;
  thread_local std::vector<SimplexIndex> tets;
  for (const auto& e : kEdges) {
    bool closed;
    if (!edge_ring(k, t[e[0]], t[e[1]], ring, tets, closed) || closed) continue;
    if (plan_edge_removal(k, t[e[0]], t[e[1]], ring, tets, closed, out, 180, &space)) return true;
  }
  return false;
}

}  // namespace

int repair_inverted(Complex& k, int max_passes, ChunkRunner* runner) {
  Space space(k);  // (no cell moves here)
  std::vector<SimplexIndex> bad;
  // In slot order, from fixed chunks of slots (each lists its own; concatenated in order).
  thread_local std::vector<std::vector<SimplexIndex>> chunk_bad;
  auto collect = [&] {
    bad.clear();
    const std::size_t slots = k.simplex_slots(), chunks = chunk_count(slots);
    if (chunk_bad.size() < chunks) chunk_bad.resize(chunks);
    std::vector<std::vector<SimplexIndex>>& lists = chunk_bad;
    for_chunks(runner, chunks, [&](std::size_t c) {
      const ChunkRange r = chunk_range(c, slots);
      lists[c].clear();
      for (std::size_t s = r.begin; s < r.end; ++s)
        if (k.simplex_alive(SimplexIndex(s)) && !detail::well_shaped(k, k.simplex(SimplexIndex(s))))
          lists[c].push_back(SimplexIndex(s));
    });
    for (std::size_t c = 0; c < chunks; ++c) bad.insert(bad.end(), lists[c].begin(), lists[c].end());
  };
  collect();
  for (int pass = 0; pass < max_passes && !bad.empty(); ++pass) {
    for (SimplexIndex s : bad) {
      if (!k.simplex_alive(s) || detail::well_shaped(k, k.simplex(s))) continue;
      Flip chosen;
      if (for_each_flip_of(k, s, &space, [&](const Flip& f) { return chosen = f, true; }))
        apply(k, chosen);
      else if (surface_flip_of(k, s, space, chosen))
        apply(k, chosen);
      else
        remove_surface_tet(k, s);
    }
    collect();
  }
  return int(bad.size());
}

QualityStats measure_quality(const Complex& k, double threshold_deg) {
  QualityStats st;
  st.min_dihedral_deg = 180;
  const double thr = threshold_deg * M_PI / 180;
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
    if (!k.simplex_alive(s)) continue;
    double q = min_dihedral(k, s);
    st.min_dihedral_deg = std::min(st.min_dihedral_deg, q * 180 / M_PI);
    st.below_threshold += q < thr;
  }
  for (CellIndex c = 0; c < k.cell_slots(); ++c)
    if (k.alive(c)) st.max_valence = std::max(st.max_valence, int(k.valence(c)));
  return st;
}

void scan_tetrahedra(const Complex& k, double min_dihedral_deg, ChunkRunner* runner, TetScan& out) {
  const double poor_dot = -std::cos(min_dihedral_deg * M_PI / 180);  // below: a poor tetrahedron
  struct Chunk {
    std::vector<SimplexIndex> inverted, poor;
    double worst = 1;
  };
  thread_local std::vector<Chunk> chunks;
  const std::size_t slots = k.simplex_slots(), count = chunk_count(slots);
  if (chunks.size() < count) chunks.resize(count);
  std::vector<Chunk>& parts = chunks;
  for_chunks(runner, count, [&](std::size_t c) {
    const ChunkRange r = chunk_range(c, slots);
    Chunk& part = parts[c];
    part.inverted.clear();
    part.poor.clear();
    double w = 1;
    for (std::size_t s = r.begin; s < r.end; ++s) {
      if (!k.simplex_alive(SimplexIndex(s))) continue;
      if (!(k.signed_volume(SimplexIndex(s)) > 0)) part.inverted.push_back(SimplexIndex(s));
      const double d = min_normal_dot(k, SimplexIndex(s));
      w = std::min(w, d);
      if (d < poor_dot) part.poor.push_back(SimplexIndex(s));
    }
    part.worst = w;
  });
  out.inverted.clear();
  out.poor.clear();
  out.worst = 1;
  out.min_dihedral_deg = min_dihedral_deg;
  for (std::size_t c = 0; c < count; ++c) {
    out.inverted.insert(out.inverted.end(), parts[c].inverted.begin(), parts[c].inverted.end());
    out.poor.insert(out.poor.end(), parts[c].poor.begin(), parts[c].poor.end());
    out.worst = std::min(out.worst, parts[c].worst);
  }
}

QualityStats improve_quality(Complex& k, const QualityOptions& o) {
  QualityStats st;
  Space space(k);  // for the flip passes (the smoothing after them moves cells)
  const double poor_dot = -std::cos(o.min_dihedral_deg * M_PI / 180);  // below: a poor tetrahedron
  thread_local std::vector<SimplexIndex> poor, fresh;
  // Tetrahedra the flips of a pass create: a later pass looks only at those (a poor tetrahedron
  // no flip could improve is not re-examined pass after pass).
  fresh.clear();
  auto do_flip = [&](const Flip& f) {
    for (int i = 0; i < f.n_removed; ++i) k.remove_simplex(f.removed[i]);
    for (int i = 0; i < f.n_added; ++i) fresh.push_back(k.add_simplex(f.added[i]));
    detail::heavy_validate(k, "flip");
    ++st.flips;
  };
  // The poor tetrahedra in slot order: the given scan's, or one of our own.
  poor.clear();
  double worst = 1;
  if (o.scan && o.scan->min_dihedral_deg == o.min_dihedral_deg) {
    poor.assign(o.scan->poor.begin(), o.scan->poor.end());
    worst = o.scan->worst;
  } else {
    thread_local TetScan own;
    scan_tetrahedra(k, o.min_dihedral_deg, o.runner, own);
    poor.swap(own.poor);
    worst = own.worst;
  }
  int remaining = int(poor.size());
  thread_local std::vector<SimplexIndex> initial;
  if (o.smooth_below_deg > 0) initial = poor;
  for (int pass = 0; pass < o.max_passes && (pass == 0 || !poor.empty()); ++pass) {
    fresh.clear();
    for (SimplexIndex s : poor) {
      if (!k.simplex_alive(s) || min_normal_dot(k, s) >= poor_dot) continue;
      Flip best;
      double best_gain = 1e-3;  // in dot units: about 1e-3 / sin(angle) radians
      bool found = false;
      for_each_flip_of(k, s, &space, [&](const Flip& f) {
        double gain = flip_quality_added(k, f) - flip_quality_removed(k, f);
        if (gain > best_gain) best = f, best_gain = gain, found = true;
        return false;
      });
      if (found) do_flip(best);
    }
    // Valence: 3-2 flips on the edges of crowded cells, when they do not make quality worse. The
    // tetrahedron count screens cells first (an interior cell's valence is tets/2 + 2).
    if (pass == 0)
      for (CellIndex c = 0; c < k.cell_slots(); ++c) {
        if (!k.alive(c) || int(k.incident(c).size()) / 2 + 2 <= o.max_valence) continue;
        if (int(k.valence(c)) <= o.max_valence) continue;
        for (CellIndex x : k.neighbours(c)) {
          Flip f;
          if (!plan_flip32(k, c, x, f)) continue;
          if (flip_quality_added(k, f) + 1e-12 >= std::min(poor_dot, flip_quality_removed(k, f))) {
            do_flip(f);
            if (int(k.valence(c)) <= o.max_valence) break;
          }
        }
      }
    ++st.passes;
    poor.clear();
    for (SimplexIndex s : fresh)
      if (k.simplex_alive(s) && min_normal_dot(k, s) < poor_dot) poor.push_back(s);
  }
  if (o.smooth_below_deg > 0) {
    const double smooth_dot = -std::cos(o.smooth_below_deg * M_PI / 180);
    thread_local std::vector<CellIndex> corners;
    corners.clear();
    for (const auto* list : {&initial, &poor})
      for (SimplexIndex s : *list)
        if (k.simplex_alive(s) && min_normal_dot(k, s) < smooth_dot)
          for (CellIndex c : k.simplex(s)) corners.push_back(c);
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    for (CellIndex c : corners) st.smoothed += smooth_cell(k, c, o.smooth_boundary);
  }
  // Final summary: one more scan (dot products only).
  if (st.flips > 0 && o.summary) {
    worst = 1;
    remaining = 0;
    for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
      if (!k.simplex_alive(s)) continue;
      double d = min_normal_dot(k, s);
      worst = std::min(worst, d);
      remaining += d < poor_dot;
    }
  }
  st.below_threshold = remaining;
  st.min_dihedral_deg = angle_of_dot(worst) * 180 / M_PI;
  for (CellIndex c = 0; o.summary && c < k.cell_slots(); ++c)
    if (k.alive(c)) st.max_valence = std::max(st.max_valence, int(k.incident(c).size()) / 2 + 2);
  return st;
}

bool smooth_cell(Complex& k, CellIndex c, bool boundary) {
  if (!k.alive(c) || k.incident(c).empty()) return false;
  const Complex::LinkShape shape = k.link_shape_3d(c);
  if (shape != Complex::LinkShape::Sphere && !(boundary && shape == Complex::LinkShape::Disk)) return false;
  // The smallest dihedral angle of c's star with c at p: the angle of the smallest normal dot
  // (angle_of_dot is monotone, so this is the smallest of the tetrahedra's min_dihedral, with
  // one arc cosine per star instead of one per tetrahedron).
  auto star_quality = [&](const Eigen::Vector3d& p) {
    double d = 1;
    for (SimplexIndex s : k.incident(c)) {
      const Simplex& t = k.simplex(s);
      Eigen::Vector3d v[4];
      for (int i = 0; i < 4; ++i) v[i] = t[i] == c ? p : pos(k, t[i]);
      d = std::min(d, min_normal_dot(v[0], v[1], v[2], v[3]));
    }
    return angle_of_dot(d);
  };
  const Eigen::Vector3d p0 = pos(k, c);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  auto nbrs = k.neighbours(c);
  if (shape == Complex::LinkShape::Sphere) {
    for (CellIndex n : nbrs) centre += pos(k, n);
    centre /= double(nbrs.size());
  } else {
    // On the boundary: towards the centre of the boundary neighbours, in the tangent plane. The
    // enclosed volume is affine in c's position with gradient along that normal (the
    // area-weighted normals of c's boundary faces), so it is kept exactly; where the surface
    // bends, at a ridge or a tip, its shape there changes.
    int m = 0;
    for (CellIndex n : nbrs)
      if (on_boundary(k, n)) centre += pos(k, n), ++m;
    if (m < 3) return false;
    centre /= double(m);
    const Eigen::Vector3d normal = boundary_normal(k, c);
    centre -= normal * normal.dot(centre - p0);
  }
  const double q0 = star_quality(p0);
  for (double f : {1.0, 0.5}) {
    Eigen::Vector3d p = p0 + f * (centre - p0);
    if (star_quality(p) > q0 + 1e-9) {
      Eigen::Map<Eigen::Vector3d>(k.position_data(c)) = p;
      return true;
    }
  }
  return false;
}

int smooth(Complex& k, int iterations) {
  int moved = 0;
  for (int it = 0; it < iterations; ++it)
    for (CellIndex c = 0; c < k.cell_slots(); ++c) moved += smooth_cell(k, c, false);
  return moved;
}

double move(Complex& k, CellIndex c, const Eigen::Vector3d& direction, double distance) {
  if (!k.alive(c) || !(distance > 0) || !(direction.squaredNorm() > 0) || !std::isfinite(distance)) return 0;
  const Eigen::Vector3d dir = direction.normalized();
  const Eigen::Vector3d p0 = pos(k, c);
  // Whether tetrahedron t is well shaped with c at p (the others where they are).
  auto shaped_with_c_at = [&](const Simplex& t, const Eigen::Vector3d& p) {
    Eigen::Vector3d v[4];
    for (int i = 0; i < 4; ++i) v[i] = t[i] == c ? p : pos(k, t[i]);
    return well_shaped(v[0], v[1], v[2], v[3]);
  };
  auto star_ok = [&](const Eigen::Vector3d& p) {
    for (SimplexIndex s : k.incident(c))
      if (!shaped_with_c_at(k.simplex(s), p)) return false;
    return true;
  };
  // Exchange neighbours: a tetrahedron of the star that the move to p would flatten is flipped
  // away across its face opposite c (2-3, else 3-2 on an edge of that face), making c adjacent
  // to the cell beyond it; failing those, any flip of such a tetrahedron whose new tetrahedra
  // with c are well shaped with c at p (a flip that suits where c is going, not where it is).
  auto exchange = [&](const Eigen::Vector3d& p) {
    thread_local std::vector<SimplexIndex> flattened;
    flattened.clear();
    for (SimplexIndex s : k.incident(c))
      if (!shaped_with_c_at(k.simplex(s), p)) flattened.push_back(s);
    for (SimplexIndex s : flattened) {  // a refused flip changes nothing: the list stays valid
      Tri f = detail::opposite_face(k.simplex(s), c);
      if (flip23(k, f[0], f[1], f[2])) return true;
      for (int i = 0; i < 3; ++i)
        if (flip32(k, f[i], f[(i + 1) % 3])) return true;
    }
    for (SimplexIndex s : flattened) {
      const bool done = for_each_flip_of(k, s, nullptr, [&](const Flip& f) {
        for (int a = 0; a < f.n_added; ++a) {
          const Simplex& u = f.added[a];
          if (std::find(u.begin(), u.end(), c) != u.end() && !shaped_with_c_at(u, p)) return false;
        }
        apply(k, f);
        return true;
      });
      if (done) return true;
    }
    return false;
  };
  double d = distance;
  int exchanges = 0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    Eigen::Vector3d p = p0 + d * dir;
    if (star_ok(p)) {
      Eigen::Map<Eigen::Vector3d>(k.position_data(c)) = p;
      detail::heavy_validate(k, "move");
      return d;
    }
    if (exchanges < 6 && exchange(p)) {
      ++exchanges;
      continue;  // retry the same distance in the new star
    }
    d *= 0.5;
  }
  return 0;
}

namespace detail {

bool transact(Complex& k, const std::vector<SimplexIndex>& removed, const std::vector<Simplex>& added,
              const std::vector<CellIndex>& check) {
  thread_local std::vector<Simplex> saved;
  thread_local std::vector<SimplexIndex> made;
  saved.clear();
  made.clear();
  for (SimplexIndex s : removed) saved.push_back(k.simplex(s));
  for (SimplexIndex s : removed) k.remove_simplex(s);
  for (const Simplex& t : added) made.push_back(k.add_simplex(t));
  bool ok = true;
  for (CellIndex c : check) {
    if (!k.alive(c)) continue;
    if (k.incident(c).empty() || k.link_shape_3d(c) == Complex::LinkShape::Invalid) {
      ok = false;
      break;
    }
  }
  if (ok) return true;
  for (auto it = made.rbegin(); it != made.rend(); ++it) k.remove_simplex(*it);
  for (const Simplex& t : saved) k.add_simplex(t);
  return false;
}

}  // namespace detail
}  // namespace sds::topo3d
