// Mesh balancing (valence bounds + Lawson flips toward Delaunay), movement by edge exchange,
// flat-triangle flips, and the mesh-maintenance stage that runs them (topology2d.h).
#include "topology/topology2d.h"

#include "topology/edge_star.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace sds::topo2d {
namespace {

using Edge = std::pair<CellIndex, CellIndex>;

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

// Angle at p of the triangle (p, q, r), in [0, pi].
double angle_at(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
  Eigen::Vector2d u = q - p, v = r - p;
  return std::atan2(std::abs(cross(u, v)), u.dot(v));
}

double min_angle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return std::min({angle_at(a, b, c), angle_at(b, c, a), angle_at(c, a, b)});
}

// Product of the two largest of three squared lengths.
double two_longest(double l0, double l1, double l2) {
  if (l0 <= l1 && l0 <= l2) return l1 * l2;
  return l1 <= l2 ? l0 * l2 : l0 * l1;
}

int max_of(const ValenceBounds& v, bool boundary) { return boundary ? v.max_boundary : v.max_interior; }
int min_of(const ValenceBounds& v, bool boundary) { return boundary ? v.min_boundary : v.min_interior; }

// Flipping ab -> cd takes a and b down by one and c and d up by one: allowed when none of them
// leaves its bounds that way (a cell already out of bounds may only move toward them).
bool keeps_bounds(const Complex& k, CellIndex a, CellIndex b, CellIndex c, CellIndex d, const ValenceBounds& vb) {
  bool ba, bb, bc, bd;
  int va = valence_of(k, a, &ba), vbv = valence_of(k, b, &bb), vc = valence_of(k, c, &bc), vd = valence_of(k, d, &bd);
  return va - 1 >= min_of(vb, ba) && vbv - 1 >= min_of(vb, bb) && vc + 1 <= max_of(vb, bc) && vd + 1 <= max_of(vb, bd);
}

// Smallest angle of the two triangles a flip of ab would make, (a,d,c) and (d,b,c).
double flipped_quality(const Complex& k, CellIndex a, CellIndex b, const EdgeStar& e) {
  return std::min(min_angle(k.pos2(a), k.pos2(e.d), k.pos2(e.c)), min_angle(k.pos2(e.d), k.pos2(b), k.pos2(e.c)));
}

void push_quad(std::vector<Edge>& work, CellIndex a, CellIndex b, CellIndex c, CellIndex d) {
  work.emplace_back(a, c);
  work.emplace_back(c, b);
  work.emplace_back(b, d);
  work.emplace_back(d, a);
}

// Flips ab (whose star is e) and queues the four outer edges of the quadrilateral.
bool flip_and_queue(Complex& k, CellIndex a, CellIndex b, const EdgeStar& e, std::vector<Edge>* work) {
  if (!flip(k, a, b)) return false;
  if (work) push_quad(*work, a, b, e.c, e.d);
  return true;
}

// Lawson's algorithm over a worklist of edges (LIFO, deterministic). Edges of moving cells
// get the move slack as hysteresis.
int lawson(Complex& k, std::vector<Edge>& work, const std::vector<std::uint8_t>* moving, const ValenceBounds& vb,
           long cap) {
  int flips = 0;
  while (!work.empty() && flips < cap) {
    auto [a, b] = work.back();
    work.pop_back();
    EdgeStar e;
    if (!edge_star(k, a, b, e)) continue;
    // alpha + beta > pi  <=>  cot alpha + cot beta < 0 (both in (0, pi)): the cheap screen;
    // the angles themselves decide against the tolerance.
    const Eigen::Vector2d pa = k.pos2(a), pb = k.pos2(b), pc = k.pos2(e.c), pd = k.pos2(e.d);
    const double cc = std::abs(cross(pa - pc, pb - pc)), cd = std::abs(cross(pa - pd, pb - pd));
    if ((pa - pc).dot(pb - pc) * cd + (pa - pd).dot(pb - pd) * cc >= 0) continue;
    double sum = angle_at(pc, pa, pb) + angle_at(pd, pa, pb);
    bool mv = moving && ((a < moving->size() && (*moving)[a]) || (b < moving->size() && (*moving)[b]));
    double tol = mv ? kMoveSlack : 1e-9;
    if (!(sum > M_PI + tol)) continue;
    if (!keeps_bounds(k, a, b, e.c, e.d, vb)) continue;
    if (flip_and_queue(k, a, b, e, &work)) ++flips;
  }
  return flips;
}

// Edges opposite an angle of more than 90 degrees: only these can fail the Delaunay test
// (two angles summing to more than pi have one above pi/2).
void obtuse_edges(const Complex& k, std::vector<Edge>& work) {
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
    if (!k.simplex_alive(s)) continue;
    const Simplex& t = k.simplex(s);
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d p = k.pos2(t[i]);
      CellIndex a = t[(i + 1) % 3], b = t[(i + 2) % 3];
      if ((k.pos2(a) - p).dot(k.pos2(b) - p) < 0) work.emplace_back(a, b);
    }
  }
}

// One repair flip for cell c out of its valence bounds; false when none is possible.
bool repair_one(Complex& k, CellIndex c, const ValenceBounds& vb, std::vector<Edge>* work) {
  bool boundary;
  int v = valence_of(k, c, &boundary);
  // The best-shaped valid flip (bounds come first: physics fixes shapes, nothing fixes valence).
  CellIndex best_a = kNone, best_b = kNone;
  double best_q = -1;
  if (v > max_of(vb, boundary)) {
    // Flip away one of c's interior edges c-x.
    for (CellIndex x : k.neighbours(c)) {
      EdgeStar e;
      if (!edge_star(k, c, x, e) || !can_flip(k, c, x) || !keeps_bounds(k, c, x, e.c, e.d, vb)) continue;
      double q = flipped_quality(k, c, x, e);
      if (q > best_q) best_q = q, best_a = c, best_b = x;
    }
  } else if (!boundary && v < vb.min_interior) {
    // Gain the neighbour across an opposite edge p-q of c's star.
    for (SimplexIndex s : k.incident(c)) {
      const Simplex& t = k.simplex(s);
      int i = t[0] == c ? 0 : t[1] == c ? 1 : 2;
      CellIndex p = t[(i + 1) % 3], q = t[(i + 2) % 3];
      EdgeStar e;
      if (!edge_star(k, p, q, e) || !can_flip(k, p, q) || !keeps_bounds(k, p, q, e.c, e.d, vb)) continue;
      double qual = flipped_quality(k, p, q, e);
      if (qual > best_q) best_q = qual, best_a = p, best_b = q;
    }
  } else {
    return false;
  }
  if (best_a == kNone) return false;
  EdgeStar e;
  edge_star(k, best_a, best_b, e);
  return flip_and_queue(k, best_a, best_b, e, work);
}

// Cells whose valence may be out of bounds: the triangle count decides quickly for most.
int repair_valence(Complex& k, const ValenceBounds& vb, std::vector<Edge>* work) {
  int flips = 0;
  const int lo = std::max(vb.min_interior, vb.min_boundary - 1), hi = std::min(vb.max_interior, vb.max_boundary - 1);
  for (CellIndex c = 0; c < k.cell_slots(); ++c) {
    if (!k.alive(c)) continue;
    int tris = int(k.incident(c).size());
    if (tris >= lo && tris <= hi) continue;  // valence tris (interior) or tris+1 (boundary): in bounds
    for (int guard = 0; guard < 16 && repair_one(k, c, vb, work); ++guard) ++flips;
  }
  return flips;
}

bool flip_flat_impl(Complex& k, SimplexIndex s, const ValenceBounds& vb, std::vector<Edge>* work) {
  if (!k.simplex_alive(s) || !is_flat(k, s)) return false;
  const Simplex t = k.simplex(s);
  // The longest edge first (a cap: the flip removes the obtuse angle), then the others (a
  // needle: the flip of its short edge separates the two close cells); the flip must raise
  // the smallest angle of the two triangles involved, and the best such flip is made.
  int order[3] = {0, 1, 2};
  auto len2 = [&](int i) { return (k.pos2(t[i]) - k.pos2(t[(i + 1) % 3])).squaredNorm(); };
  std::sort(order, order + 3, [&](int x, int y) { return len2(x) > len2(y) || (len2(x) == len2(y) && x < y); });
  int best = -1;
  double best_gain = 0;
  for (int i : order) {
    CellIndex a = t[i], b = t[(i + 1) % 3];
    EdgeStar e;
    if (!edge_star(k, a, b, e) || !can_flip(k, a, b) || !keeps_bounds(k, a, b, e.c, e.d, vb)) continue;
    double before = std::min(min_angle(k.pos2(a), k.pos2(b), k.pos2(e.c)), min_angle(k.pos2(b), k.pos2(a), k.pos2(e.d)));
    double gain = flipped_quality(k, a, b, e) - before;
    if (gain > best_gain) best_gain = gain, best = i;
  }
  if (best < 0) return false;
  CellIndex a = t[best], b = t[(best + 1) % 3];
  EdgeStar e;
  edge_star(k, a, b, e);
  return flip_and_queue(k, a, b, e, work);
}

bool move_flip_impl(Complex& k, CellIndex c, const Eigen::Vector2d& dir, double slack, const ValenceBounds& vb,
                    std::vector<Edge>* work) {
  if (!k.alive(c) || !(dir.squaredNorm() > 0) || !std::isfinite(dir.squaredNorm())) return false;
  const Eigen::Vector2d pc = k.pos2(c);
  for (SimplexIndex s : k.incident(c)) {
    const Simplex& t = k.simplex(s);
    int i = t[0] == c ? 0 : t[1] == c ? 1 : 2;
    CellIndex p = t[(i + 1) % 3], q = t[(i + 2) % 3];
    // dir inside the sector of (c, p, q): counter-clockwise from c->p, before c->q.
    if (!(cross(k.pos2(p) - pc, dir) >= 0 && cross(dir, k.pos2(q) - pc) > 0)) continue;
    EdgeStar e;  // edge p->q: (p, q, c) and (q, p, d)
    if (!edge_star(k, p, q, e)) return false;
    double sum = angle_at(pc, k.pos2(p), k.pos2(q)) + angle_at(k.pos2(e.d), k.pos2(p), k.pos2(q));
    if (!(sum > M_PI - slack)) return false;
    if (!can_flip(k, p, q) || !keeps_bounds(k, p, q, e.c, e.d, vb)) return false;
    return flip_and_queue(k, p, q, e, work);
  }
  return false;
}

int repair_inverted(Complex& k, std::vector<SimplexIndex>& bad, std::vector<Edge>* work) {
  int flips = 0;
  for (int round = 0; round < 3 && !bad.empty(); ++round) {
    for (SimplexIndex s : bad) {
      if (!k.simplex_alive(s) || k.signed_volume(s) > 0) continue;
      const Simplex t = k.simplex(s);
      int best = -1;
      double best_q = -1;
      for (int i = 0; i < 3; ++i) {
        CellIndex a = t[i], b = t[(i + 1) % 3];
        EdgeStar e;
        if (!edge_star(k, a, b, e) || !can_flip(k, a, b)) continue;
        double q = flipped_quality(k, a, b, e);
        if (q > best_q) best_q = q, best = i;
      }
      if (best < 0) continue;
      CellIndex a = t[best], b = t[(best + 1) % 3];
      EdgeStar e;
      edge_star(k, a, b, e);
      flips += flip_and_queue(k, a, b, e, work);
    }
    // Flips only make positive triangles, so the list of inverted ones only shrinks.
    std::vector<SimplexIndex> left;
    for (SimplexIndex s : bad)
      if (k.simplex_alive(s) && !(k.signed_volume(s) > 0)) left.push_back(s);
    bad.swap(left);
  }
  return flips;
}

}  // namespace

int valence_of(const Complex& k, CellIndex c, bool* boundary) {
  const auto& inc = k.incident(c);
  // Each incident triangle, rotated to (c, next, prev), contributes link edge next -> prev.
  // A link vertex that is some edge's tail but no edge's head starts a path: c is on the
  // boundary, and the link has one vertex more than edges per path.
  constexpr int kSmall = 32;
  std::array<CellIndex, kSmall> nx, pv;
  std::vector<CellIndex> big_nx, big_pv;
  const int n = int(inc.size());
  CellIndex* next = nx.data();
  CellIndex* prev = pv.data();
  if (n > kSmall) {
    big_nx.resize(std::size_t(n));
    big_pv.resize(std::size_t(n));
    next = big_nx.data();
    prev = big_pv.data();
  }
  for (int j = 0; j < n; ++j) {
    const Simplex& t = k.simplex(inc[std::size_t(j)]);
    int i = t[0] == c ? 0 : t[1] == c ? 1 : 2;
    next[j] = t[(i + 1) % 3];
    prev[j] = t[(i + 2) % 3];
  }
  int starts = 0;
  for (int j = 0; j < n; ++j) {
    bool headed = false;
    for (int m = 0; m < n && !headed; ++m) headed = prev[m] == next[j];
    starts += !headed;
  }
  if (boundary) *boundary = starts > 0;
  return n + starts;
}

int balance(Complex& k, int max_passes, const ValenceBounds& bounds) {
  std::vector<Edge> work;
  int flips = repair_valence(k, bounds, &work);
  obtuse_edges(k, work);
  long cap = long(std::max(1, max_passes)) * long(k.simplex_count() + 1);
  return flips + lawson(k, work, nullptr, bounds, cap);
}

bool move_flip(Complex& k, CellIndex c, const Eigen::Vector2d& dir, double slack, const ValenceBounds& bounds) {
  return move_flip_impl(k, c, dir, slack, bounds, nullptr);
}

bool is_flat(const Complex& k, SimplexIndex s) {
  const Simplex& t = k.simplex(s);
  const Eigen::Vector2d a = k.pos2(t[0]), b = k.pos2(t[1]), c = k.pos2(t[2]);
  // The smallest angle lies between the two longest edges: sin^2 = cross^2 / (l1^2 l2^2).
  double cr = cross(b - a, c - a);
  double s2 = std::sin(kFlatAngle);
  return cr * cr < s2 * s2 * two_longest((b - c).squaredNorm(), (c - a).squaredNorm(), (a - b).squaredNorm());
}

bool flip_flat(Complex& k, SimplexIndex s, const ValenceBounds& bounds) {
  return flip_flat_impl(k, s, bounds, nullptr);
}

int repair_inverted(Complex& k) {
  std::vector<SimplexIndex> bad;
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s)
    if (k.simplex_alive(s) && !(k.signed_volume(s) > 0)) bad.push_back(s);
  return bad.empty() ? 0 : repair_inverted(k, bad, nullptr);
}

MaintenanceReport maintain(Complex& k, const double* move_x, const double* move_y, std::size_t move_slots,
                           const ValenceBounds& bounds) {
  MaintenanceReport r;
  std::vector<Edge> work;
  std::vector<SimplexIndex> bad, flat;
  // One pass over the triangles: inverted ones, flat ones, and the edges opposite an obtuse
  // angle (the only candidates for the Delaunay test).
  const double s2 = std::sin(kFlatAngle) * std::sin(kFlatAngle);
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
    if (!k.simplex_alive(s)) continue;
    const Simplex& t = k.simplex(s);
    const Eigen::Vector2d a = k.pos2(t[0]), b = k.pos2(t[1]), c = k.pos2(t[2]);
    const Eigen::Vector2d u = b - a, v = c - a, w = c - b;
    const double cr = cross(u, v);
    if (!(cr > 0)) {
      bad.push_back(s);
      continue;
    }
    if (u.dot(v) < 0) work.emplace_back(t[1], t[2]);
    if (u.dot(w) > 0) work.emplace_back(t[2], t[0]);
    if (v.dot(w) < 0) work.emplace_back(t[0], t[1]);
    if (cr * cr < s2 * two_longest(u.squaredNorm(), v.squaredNorm(), w.squaredNorm())) flat.push_back(s);
  }
  // (1) Inverted triangles.
  if (!bad.empty()) r.inverted_flips = repair_inverted(k, bad, &work);
  r.inverted_left = bad.size();
  // (2) Movement by edge exchange.
  std::vector<std::uint8_t> moving;
  if (move_x && move_y && move_slots) {
    moving.assign(k.cell_slots(), 0);
    for (CellIndex c = 0; c < std::min<std::size_t>(move_slots, k.cell_slots()); ++c) {
      if (!k.alive(c)) continue;
      Eigen::Vector2d f(move_x[c], move_y[c]);
      if (!(f.squaredNorm() > 0) || !std::isfinite(f.squaredNorm())) continue;
      moving[c] = 1;
      r.move_flips += move_flip_impl(k, c, f, kMoveSlack, bounds, &work);
    }
  }
  // (3) Flat triangles (only when nothing is left inverted: that repair is the caller's).
  if (bad.empty())
    for (SimplexIndex s : flat) r.flat_flips += flip_flat_impl(k, s, bounds, &work);
  // (4) Valence repair, then Lawson flips with hysteresis for moving cells.
  r.valence_flips = repair_valence(k, bounds, &work);
  r.delaunay_flips = lawson(k, work, moving.empty() ? nullptr : &moving, bounds, 4L * long(k.simplex_count() + 1));
  return r;
}

}  // namespace sds::topo2d
