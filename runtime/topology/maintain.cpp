// Mesh balancing (valence bounds + Lawson flips toward Delaunay), movement by edge exchange,
// flat-triangle flips, and the mesh-maintenance stage that runs them (topology2d.h).
#include "topology/topology2d.h"

#include "topology/edge_star.h"
#include "sim/parallel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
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

// The product of the two largest of three non-negative numbers: the largest pairwise product
// (the same product, bit for bit, as choosing the pair), without data-dependent branches.
double two_longest(double l0, double l1, double l2) {
  return std::max(std::max(l0 * l1, l0 * l2), l1 * l2);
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

// Lawson's screen of edge ab: true when it may fail the Delaunay test, i.e. it is an interior
// edge (its star goes to e) and alpha + beta > pi  <=>  cot alpha + cot beta < 0 (both in
// (0, pi)); the angles themselves then decide against the tolerance.
bool may_fail_delaunay(const Complex& k, CellIndex a, CellIndex b, EdgeStar& e) {
  if (!edge_star(k, a, b, e)) return false;
  const Eigen::Vector2d pa = k.pos2(a), pb = k.pos2(b), pc = k.pos2(e.c), pd = k.pos2(e.d);
  const double cc = std::abs(cross(pa - pc, pb - pc)), cd = std::abs(cross(pa - pd, pb - pd));
  return (pa - pc).dot(pb - pc) * cd + (pa - pd).dot(pb - pd) * cc < 0;
}

struct LawsonScratch {
  std::vector<std::uint8_t> screen;   // per queued edge: may_fail_delaunay() before any flip
  std::vector<std::uint8_t> touched;  // per cell slot: in the quadrilateral of a flip made since
  std::vector<Edge> pushed;           // edges queued by the flips
};

// Lawson's algorithm over a worklist of edges (LIFO, deterministic). Edges of moving cells
// get the move slack as hysteresis. The screen of every queued edge runs first, on `runner`
// (read-only); an edge it clears is skipped unless a flip touched a or b before the edge's
// turn: the screen reads only the two triangles on ab and their cells' positions (flips do
// not move cells), and a flip that changes a triangle on ab has both a and b in its
// quadrilateral. So the flips are the ones of screening every edge in turn.
int lawson(Complex& k, std::vector<Edge>& work, const std::vector<std::uint8_t>* moving, const ValenceBounds& vb,
           long cap, ChunkRunner* runner = nullptr) {
  thread_local LawsonScratch scratch;
  LawsonScratch& w = scratch;  // the caller's (a thread_local named in a chunk is the worker's own)
  w.screen.resize(work.size());
  for_chunks(runner, chunk_count(work.size()), [&](std::size_t chunk) {
    const ChunkRange range = chunk_range(chunk, work.size());
    EdgeStar e;
    for (std::size_t q = range.begin; q < range.end; ++q) w.screen[q] = may_fail_delaunay(k, work[q].first, work[q].second, e);
  });
  w.touched.assign(k.cell_slots(), 0);
  w.pushed.clear();
  int flips = 0;
  std::size_t queued = work.size();
  while ((!w.pushed.empty() || queued > 0) && flips < cap) {
    Edge ab;
    if (!w.pushed.empty()) {  // the top of the stack: what the last flips queued
      ab = w.pushed.back();
      w.pushed.pop_back();
    } else {
      ab = work[--queued];
      if (!w.screen[queued] && !w.touched[ab.first] && !w.touched[ab.second]) continue;
    }
    const auto [a, b] = ab;
    EdgeStar e;
    if (!may_fail_delaunay(k, a, b, e)) continue;
    const Eigen::Vector2d pa = k.pos2(a), pb = k.pos2(b), pc = k.pos2(e.c), pd = k.pos2(e.d);
    double sum = angle_at(pc, pa, pb) + angle_at(pd, pa, pb);
    bool mv = moving && ((a < moving->size() && (*moving)[a]) || (b < moving->size() && (*moving)[b]));
    double tol = mv ? kMoveSlack : 1e-9;
    if (!(sum > M_PI + tol)) continue;
    if (!keeps_bounds(k, a, b, e.c, e.d, vb)) continue;
    if (flip_and_queue(k, a, b, e, &w.pushed)) {
      ++flips;
      for (CellIndex c : {a, b, e.c, e.d}) w.touched[c] = 1;
    }
  }
  work.clear();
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

// --- local folds ---

// Total angle of c's triangles at c.
double turning(const Complex& k, CellIndex c) {
  double sum = 0;
  const Eigen::Vector2d pc = k.pos2(c);
  for (SimplexIndex s : k.incident(c)) {
    const Simplex& t = k.simplex(s);
    int i = t[0] == c ? 0 : t[1] == c ? 1 : 2;
    sum += angle_at(pc, k.pos2(t[(i + 1) % 3]), k.pos2(t[(i + 2) % 3]));
  }
  return sum;
}

bool star_positive(const Complex& k, CellIndex c) {
  for (SimplexIndex s : k.incident(c))
    if (!(k.signed_volume(s) > 0)) return false;
  return true;
}

struct FoldScratch {
  std::vector<CellIndex> ring;
  std::vector<std::uint64_t> link_sum;  // per cell: sum of link-edge tails minus heads (0: interior)
  std::vector<CellIndex> boundary;      // boundary cells, increasing slot
  std::vector<std::array<CellIndex, 2>> edges, by_end;  // boundary edges (from, to), sorted by from / to
  std::vector<std::size_t> candidates;
  std::vector<Eigen::Vector2d> poly, poly_next;  // unfold: the kernel polygon being clipped
  struct Chunk {  // maintain()'s triangle pass, per chunk of triangle slots
    std::vector<Edge> work;  // its first `queued` (the vector only grows: room for three per slot)
    std::size_t queued = 0;
    std::vector<SimplexIndex> bad, flat;
    bool not_positive = false;  // a triangle whose signed area (half the cross product) is not > 0
  };
  std::vector<Chunk> chunks;
};

FoldScratch& fold_scratch() {
  thread_local FoldScratch s;
  return s;
}

bool properly_cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r, const Eigen::Vector2d& s) {
  const double o1 = cross(q - p, r - p), o2 = cross(q - p, s - p), o3 = cross(s - r, p - r), o4 = cross(s - r, q - r);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0));
}

// Local fold crossings among the boundary edges of the cells in w.boundary (each boundary cell
// has one outgoing boundary edge: cell -> first cell of its link path).
std::size_t count_crossings(const Complex& k, FoldScratch& w) {
  w.edges.clear();
  for (CellIndex b : w.boundary) {
    bool closed;
    if (!k.link_2d(b, w.ring, closed) || closed) continue;
    w.edges.push_back({b, w.ring.front()});
  }
  w.by_end = w.edges;
  std::sort(w.by_end.begin(), w.by_end.end(), [](const auto& x, const auto& y) { return x[1] < y[1] || (x[1] == y[1] && x[0] < y[0]); });
  auto index_of = [&](const std::array<CellIndex, 2>& e) {
    return std::size_t(std::lower_bound(w.edges.begin(), w.edges.end(), e) - w.edges.begin());
  };
  std::size_t count = 0;
  for (std::size_t i = 0; i < w.edges.size(); ++i) {
    const CellIndex a = w.edges[i][0], b = w.edges[i][1];
    // Boundary edges with an endpoint adjacent to a or b: those leaving or entering a neighbour.
    w.candidates.clear();
    for (CellIndex u : {a, b})
      for (SimplexIndex s : k.incident(u))
        for (int j = 0; j < 3; ++j) {
          const CellIndex x = k.simplex(s)[j];
          auto out = std::lower_bound(w.edges.begin(), w.edges.end(), std::array<CellIndex, 2>{x, 0});
          if (out != w.edges.end() && (*out)[0] == x) w.candidates.push_back(std::size_t(out - w.edges.begin()));
          auto in = std::lower_bound(w.by_end.begin(), w.by_end.end(), x,
                                     [](const std::array<CellIndex, 2>& e, CellIndex v) { return e[1] < v; });
          for (; in != w.by_end.end() && (*in)[1] == x; ++in) w.candidates.push_back(index_of(*in));
        }
    std::sort(w.candidates.begin(), w.candidates.end());
    w.candidates.erase(std::unique(w.candidates.begin(), w.candidates.end()), w.candidates.end());
    for (std::size_t j : w.candidates) {
      if (j <= i) continue;  // each pair once
      const CellIndex c = w.edges[j][0], d = w.edges[j][1];
      if (a == c || a == d || b == c || b == d) continue;
      count += properly_cross(k.pos2(a), k.pos2(b), k.pos2(c), k.pos2(d));
    }
  }
  return count;
}

}  // namespace

bool is_folded(const Complex& k, CellIndex c) {
  if (!k.alive(c)) return false;
  bool boundary;
  valence_of(k, c, &boundary);
  return boundary && turning(k, c) > 2 * M_PI;
}

bool unfold(Complex& k, CellIndex c) {
  FoldScratch& w = fold_scratch();
  bool closed;
  if (!is_folded(k, c) || !star_positive(k, c) || !k.link_2d(c, w.ring, closed) || closed || w.ring.size() < 3)
    return false;
  const std::vector<CellIndex>& ring = w.ring;
  const Eigen::Vector2d pc = k.pos2(c), first = k.pos2(ring.front()), last = k.pos2(ring.back());
  // Valid at x: every triangle of the star and the closing (x, last, first) well shaped, and the
  // star then turning through less than 2pi (the closed star winds once around x).
  auto valid = [&](const Eigen::Vector2d& x) {
    if (!well_shaped(x, last, first)) return false;
    double sum = angle_at(x, last, first);
    for (std::size_t j = 0; j + 1 < ring.size(); ++j) {
      const Eigen::Vector2d p = k.pos2(ring[j]), q = k.pos2(ring[j + 1]);
      if (!well_shaped(x, p, q)) return false;
      sum += angle_at(x, p, q);
    }
    return std::abs(sum - 2 * M_PI) < 1e-6;
  };
  // Where x may go: the kernel of the closed link polygon ring[0] .. ring[m] (left of each of its
  // directed edges, the closing edge last -> first included), a bounding box clipped by each
  // half-plane. Candidates: the kernel's point closest to c, then part of the way from it to the
  // kernel's centre (well-shapedness needs a margin), then the centre itself.
  std::vector<Eigen::Vector2d>& poly = w.poly;
  std::vector<Eigen::Vector2d>& next = w.poly_next;
  Eigen::Vector2d lo = pc, hi = pc;
  for (CellIndex r : ring) lo = lo.cwiseMin(k.pos2(r)), hi = hi.cwiseMax(k.pos2(r));
  poly = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  const std::size_t m = ring.size();
  for (std::size_t j = 0; j < m && !poly.empty(); ++j) {
    const Eigen::Vector2d a = k.pos2(ring[j]), b = k.pos2(ring[(j + 1) % m]);  // j = m-1: last -> first
    next.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& p = poly[i];
      const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
      const double sp = cross(b - a, p - a), sq = cross(b - a, q - a);
      if (sp >= 0) next.push_back(p);
      if ((sp >= 0) != (sq >= 0)) next.push_back(p + (sp / (sp - sq)) * (q - p));
    }
    poly.swap(next);
  }
  if (poly.size() < 3) return false;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : poly) centre += p;
  centre /= double(poly.size());
  Eigen::Vector2d closest = centre;
  double best = INFINITY;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - p;
    const double t = e.squaredNorm() > 0 ? std::clamp((pc - p).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    const Eigen::Vector2d x = p + t * e;
    if ((x - pc).squaredNorm() < best) best = (x - pc).squaredNorm(), closest = x;
  }
  for (double s : {0.05, 0.15, 0.3, 0.6, 1.0}) {
    const Eigen::Vector2d x = closest + s * (centre - closest);
    if (valid(x)) {
      k.pos2(c) = x;
      return true;
    }
  }
  return false;
}

std::size_t local_fold_crossings(const Complex& k) {
  FoldScratch& w = fold_scratch();
  w.boundary.clear();
  for (CellIndex c = 0; c < k.cell_slots(); ++c) {
    bool boundary;
    if (k.alive(c) && !k.incident(c).empty() && (valence_of(k, c, &boundary), boundary)) w.boundary.push_back(c);
  }
  return count_crossings(k, w);
}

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
                           const ValenceBounds& bounds, ChunkRunner* runner,
                           const std::vector<CellIndex>* boundary_cells, bool count_folds, bool stop_if_inverted) {
  MaintenanceReport r;
  std::vector<Edge> work;
  std::vector<SimplexIndex> bad, flat;
  // Boundary cells, from the same pass: each triangle (a, b, c) gives a the link edge b -> c;
  // the tails minus the heads sum to zero around a cycle and to first - last along a path
  // (distinct cells), so a non-zero sum marks a boundary cell (the complex is valid here).
  FoldScratch& fw = fold_scratch();
  // Gathered per cell (integer sums: the same for any order), in fixed chunks on the runner.
  const std::size_t cells = k.cell_slots(), slots = k.simplex_slots();
  fw.link_sum.resize(cells);
  if (!boundary_cells) for_chunks(runner, chunk_count(cells), [&](std::size_t chunk) {
    const ChunkRange range = chunk_range(chunk, cells);
    for (std::size_t c = range.begin; c < range.end; ++c) {
      std::uint64_t sum = 0;
      if (k.alive(static_cast<CellIndex>(c)))
        for (SimplexIndex s : k.incident(static_cast<CellIndex>(c))) {
          const Simplex& t = k.simplex(s);
          const int i = t[0] == c ? 0 : t[1] == c ? 1 : 2;
          sum += std::uint64_t(t[(i + 1) % 3]) - std::uint64_t(t[(i + 2) % 3]);
        }
      fw.link_sum[c] = sum;
    }
  });
  // One pass over the triangles: inverted ones, flat ones, and the edges opposite an obtuse
  // angle (the only candidates for the Delaunay test); per chunk, then joined in chunk order
  // (the lists of a serial pass).
  const double s2 = std::sin(kFlatAngle) * std::sin(kFlatAngle);
  const std::size_t triangle_chunks = chunk_count(slots);
  if (fw.chunks.size() < triangle_chunks) fw.chunks.resize(triangle_chunks);
  for_chunks(runner, triangle_chunks, [&](std::size_t chunk) {
    FoldScratch::Chunk& out = fw.chunks[chunk];
    out.bad.clear(), out.flat.clear();
    out.not_positive = false;
    const ChunkRange range = chunk_range(chunk, slots);
    // The obtuse tests are data-dependent: each edge is written and kept or not without a
    // branch (a cursor over room for three per triangle).
    if (out.work.size() < 3 * (range.end - range.begin)) out.work.resize(3 * (range.end - range.begin));
    Edge* work_out = out.work.data();
    std::size_t kept = 0;
    for (std::size_t slot = range.begin; slot < range.end; ++slot) {
      const auto s = static_cast<SimplexIndex>(slot);
      if (!k.simplex_alive(s)) continue;
      const Simplex& t = k.simplex(s);
      const Eigen::Vector2d a = k.pos2(t[0]), b = k.pos2(t[1]), c = k.pos2(t[2]);
      const Eigen::Vector2d u = b - a, v = c - a, w = c - b;
      const double cr = cross(u, v);
      // Complex::signed_volume is 0.5 cr, which is 0 for the smallest positive cr: that too.
      out.not_positive |= !(0.5 * cr > 0);
      if (!(cr > 0)) {
        out.bad.push_back(s);
        continue;
      }
      work_out[kept] = Edge(t[1], t[2]);
      kept += u.dot(v) < 0;
      work_out[kept] = Edge(t[2], t[0]);
      kept += u.dot(w) > 0;
      work_out[kept] = Edge(t[0], t[1]);
      kept += v.dot(w) < 0;
      if (cr * cr < s2 * two_longest(u.squaredNorm(), v.squaredNorm(), w.squaredNorm())) out.flat.push_back(s);
    }
    out.queued = kept;
  });
  if (stop_if_inverted)
    for (std::size_t chunk = 0; chunk < triangle_chunks; ++chunk)
      if (fw.chunks[chunk].not_positive) {
        r.stopped = true;
        return r;
      }
  for (std::size_t chunk = 0; chunk < triangle_chunks; ++chunk) {
    const FoldScratch::Chunk& out = fw.chunks[chunk];
    work.insert(work.end(), out.work.begin(), out.work.begin() + static_cast<std::ptrdiff_t>(out.queued));
    bad.insert(bad.end(), out.bad.begin(), out.bad.end());
    flat.insert(flat.end(), out.flat.begin(), out.flat.end());
  }
  // (1) Inverted triangles.
  if (!bad.empty()) r.inverted_flips = repair_inverted(k, bad, &work);
  r.inverted_left = bad.size();
  // (1b) Local folds of the boundary (flips keep the boundary cells: they exchange interior
  // edges only). A moved cell's triangles are queued for the flat and Delaunay passes.
  if (boundary_cells) {
    fw.boundary.assign(boundary_cells->begin(), boundary_cells->end());
  } else {
    fw.boundary.clear();
    for (CellIndex c = 0; c < k.cell_slots(); ++c)
      if (fw.link_sum[c] != 0 && k.alive(c)) fw.boundary.push_back(c);
  }
  for (CellIndex c : fw.boundary) {
    if (!is_folded(k, c) || !unfold(k, c)) continue;
    ++r.fold_moves;
    for (SimplexIndex s : k.incident(c)) {
      const Simplex& t = k.simplex(s);
      flat.push_back(s);
      work.emplace_back(t[0], t[1]), work.emplace_back(t[1], t[2]), work.emplace_back(t[2], t[0]);
    }
  }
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
  r.delaunay_flips = lawson(k, work, moving.empty() ? nullptr : &moving, bounds, 4L * long(k.simplex_count() + 1), runner);
  if (count_folds) r.folds_left = count_crossings(k, fw);  // fw.boundary: flips kept the boundary cells
  return r;
}

}  // namespace sds::topo2d
