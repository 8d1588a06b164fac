// Cell division in 3D (issue 5): the mother's star is split along a cycle (or, on the boundary,
// a path) of link edges chosen by the plane through the cell perpendicular to the direction.
#include "topology3d/detail.h"
#include "topology3d/topology3d.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sds::topo3d {
namespace {

using detail::pos;
using detail::Tri;
using Shape = Complex::LinkShape;

// Placeholders for the daughters in a planned tetrahedron.
constexpr CellIndex kFore = kNone - 1;
constexpr CellIndex kAft = kNone - 2;

enum class Mode { Internal, Along, Away };

struct LinkTri {
  Tri v;             // oriented outward from the mother
  SimplexIndex tet;  // the mother's tetrahedron it comes from
  int nb[3];         // the link triangle across edge (v[j], v[j+1]); -1 on the link's boundary
  int lv[3];         // local ids of v (positions in Scratch::verts)
  double score;      // how far along the direction its centre lies (cosine)
};

struct Scratch {
  std::vector<LinkTri> tris;
  std::vector<CellIndex> verts;  // the link's cells, in first-use order (local vertex ids by position)
  // Local vertex id of a cell: lid[c], valid while mark[c] == epoch (one epoch per link built).
  std::vector<std::uint32_t> mark, lid;
  std::uint32_t epoch = 0;
  std::vector<int> edge_use;     // per local edge (lo, hi), lo * V + hi: first use 3*tri+j, -1 none, -2 two
  std::vector<int> vin;          // per local vertex: F triangles using it
  std::vector<char> in_f;
  std::vector<int> order;  // the greedy growth order of F
  std::vector<char> in_g, in_front;  // growth: in F so far; in the front (next to F, not in it)
  std::vector<int> front;
  bool grow_stuck = false;  // no triangle can join F any more
  std::vector<Tri> fore_link, aft_link;
  std::vector<Simplex> plan;
  std::vector<SimplexIndex> removed;  // realise: the mother's star
  std::vector<Simplex> added;         // realise: the daughters' stars
  bool boundary = false;  // the link has boundary edges: c is on the organism's boundary
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// The mother's link with triangle adjacency; false if an edge of it is in 3+ triangles. Linear
// in the star: local vertex ids through per-cell marks, link edges matched in a V x V table.
bool build_link(const Complex& k, CellIndex c, Scratch& w) {
  w.tris.clear();
  w.verts.clear();
  w.boundary = false;
  if (w.mark.size() < k.cell_slots()) w.mark.resize(k.cell_slots(), 0), w.lid.resize(k.cell_slots(), 0);
  if (++w.epoch == 0) std::fill(w.mark.begin(), w.mark.end(), 0), w.epoch = 1;
  for (SimplexIndex s : k.incident(c)) {
    LinkTri t;
    t.v = detail::opposite_face(k.simplex(s), c);
    t.tet = s;
    t.nb[0] = t.nb[1] = t.nb[2] = -1;
    t.score = 0;
    for (int j = 0; j < 3; ++j) {
      const CellIndex x = t.v[j];
      if (w.mark[x] != w.epoch) w.mark[x] = w.epoch, w.lid[x] = std::uint32_t(w.verts.size()), w.verts.push_back(x);
      t.lv[j] = int(w.lid[x]);
    }
    w.tris.push_back(t);
  }
  if (w.tris.empty()) return false;
  const std::size_t nv = w.verts.size();
  w.edge_use.assign(nv * nv, -1);
  for (int i = 0; i < int(w.tris.size()); ++i)
    for (int j = 0; j < 3; ++j) {
      LinkTri& t = w.tris[i];
      const int a = t.lv[j], b = t.lv[(j + 1) % 3];
      int& use = w.edge_use[std::size_t(std::min(a, b)) * nv + std::size_t(std::max(a, b))];
      if (use == -2) return false;  // a third triangle on this edge
      if (use == -1) {
        use = 3 * i + j;
        continue;
      }
      LinkTri& o = w.tris[use / 3];
      o.nb[use % 3] = i;
      t.nb[j] = use / 3;
      use = -2;
    }
  for (const LinkTri& t : w.tris) w.boundary |= t.nb[0] < 0 || t.nb[1] < 0 || t.nb[2] < 0;
  return true;
}

void score_link(const Complex& k, CellIndex c, const Eigen::Vector3d& dir, Scratch& w) {
  const Eigen::Vector3d pc = pos(k, c);
  for (LinkTri& t : w.tris) {
    Eigen::Vector3d m = (pos(k, t.v[0]) + pos(k, t.v[1]) + pos(k, t.v[2])) / 3.0 - pc;
    double l = m.norm();
    t.score = l > 0 ? m.dot(dir) / l : 0;
  }
}

// Outward normal from the link's boundary edges: edge (u, v) of link triangle (u, v, w) is the
// boundary face (c, u, v), whose outward side is away from w.
Eigen::Vector3d link_boundary_normal(const Complex& k, CellIndex c, const Scratch& w) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const Eigen::Vector3d pc = pos(k, c);
  for (const LinkTri& t : w.tris)
    for (int j = 0; j < 3; ++j) {
      if (t.nb[j] >= 0) continue;
      Eigen::Vector3d n = (pos(k, t.v[j]) - pc).cross(pos(k, t.v[(j + 1) % 3]) - pc);
      if (n.dot(pos(k, t.v[(j + 2) % 3]) - pc) > 0) n = -n;
      sum += 0.5 * n;
    }
  double l = sum.norm();
  return l > 0 ? Eigen::Vector3d(sum / l) : Eigen::Vector3d::Zero();
}

// Grows F greedily from the triangle furthest along the direction, keeping it a disk, and
// records the order (a prefix of it is F for each size).
// Lazily: grow_start() places the seed, grow_to(f) extends the order to f triangles (or as far
// as it goes); the order does not depend on where it is stopped. Each step picks, among the
// triangles next to F (the front), the one of highest score (the lowest index on a tie).
void grow_add(Scratch& w, int t) {
  w.in_g[t] = 1;
  for (int lv : w.tris[t].lv) ++w.vin[lv];
  w.order.push_back(t);
  for (int o : w.tris[t].nb)
    if (o >= 0 && !w.in_g[o] && !w.in_front[o]) w.in_front[o] = 1, w.front.push_back(o);
}

void grow_start(Scratch& w) {
  const int n = int(w.tris.size());
  w.in_g.assign(n, 0);
  w.in_front.assign(n, 0);
  w.front.clear();
  w.vin.assign(w.verts.size(), 0);
  w.order.clear();
  w.grow_stuck = false;
  int seed = -1;
  for (int t = 0; t < n; ++t)
    if (seed < 0 || w.tris[t].score > w.tris[seed].score) seed = t;
  if (seed < 0) {
    w.grow_stuck = true;
    return;
  }
  grow_add(w, seed);
}

void grow_to(Scratch& w, int f) {
  const int n = int(w.tris.size());
  while (!w.grow_stuck && int(w.order.size()) < std::min(f, n - 1)) {
    int best = -1;
    std::size_t best_at = 0;
    for (std::size_t i = 0; i < w.front.size(); ++i) {
      const int t = w.front[i];
      const LinkTri& x = w.tris[t];
      int shared = 0, edge = -1;
      for (int j = 0; j < 3; ++j)
        if (x.nb[j] >= 0 && w.in_g[x.nb[j]]) ++shared, edge = j;
      if (shared == 3) continue;
      // One shared edge: the opposite corner must be new to F, or F would pinch there.
      if (shared == 1 && w.vin[x.lv[(edge + 2) % 3]] > 0) continue;
      if (best < 0 || x.score > w.tris[best].score || (x.score == w.tris[best].score && t < best)) best = t, best_at = i;
    }
    if (best < 0) {
      w.grow_stuck = true;
      break;
    }
    w.front[best_at] = w.front.back();
    w.front.pop_back();
    w.in_front[best] = 0;
    grow_add(w, best);
  }
}

// The tetrahedra replacing the star when F is the first `f` triangles of the growth order, and
// whether the daughters' links are what `mode` needs.
bool plan_split(Scratch& w, int f, Mode mode) {
  const int n = int(w.tris.size());
  w.in_f.assign(n, 0);
  for (int i = 0; i < f; ++i) w.in_f[w.order[i]] = 1;
  w.plan.clear();
  w.fore_link.clear();
  w.aft_link.clear();
  for (int t = 0; t < n; ++t) {
    const LinkTri& x = w.tris[t];
    (w.in_f[t] ? w.fore_link : w.aft_link).push_back(x.v);
    if (!w.in_f[t]) continue;
    for (int j = 0; j < 3; ++j) {
      // Away, F's edges on the link's boundary are interface edges too: the boundary face
      // (c, u, v) passes to the aft daughter, over the fore one, which so becomes interior.
      int o = x.nb[j];
      if (o < 0 ? mode != Mode::Away : w.in_f[o]) continue;
      CellIndex u = x.v[j], v = x.v[(j + 1) % 3];
      w.plan.push_back({kFore, v, u, kAft});
      w.fore_link.push_back({v, u, kAft});
      w.aft_link.push_back({u, v, kFore});
    }
  }
  if (w.plan.empty()) return false;
  // Internal: grow() keeps F a disk (one shared edge and a new corner, or two shared edges
  // closing a corner), so the fore link (F coned over its boundary cycle) is a sphere, and so
  // is the aft link (the complement of a disk in a sphere is a disk). On the boundary the
  // result depends on where F meets the link's boundary, so both links are classified.
  if (mode == Mode::Internal) return true;
  Shape fs = classify_surface(w.fore_link.data(), w.fore_link.size());
  Shape as = classify_surface(w.aft_link.data(), w.aft_link.size());
  switch (mode) {
    case Mode::Internal: return fs == Shape::Sphere && as == Shape::Sphere;
    case Mode::Along: return fs == Shape::Disk && as == Shape::Disk;
    case Mode::Away: return fs == Shape::Sphere && as == Shape::Disk;
  }
  return false;
}

// Where the daughters of the current plan go: fore at c + fore·axis, aft at c − aft·axis. Every
// tetrahedron the plan adds is positive for some placement on a line through c exactly when
// the interface edges wind one way around that line's axis: the tetrahedron (fore, v, u, aft)
// on the interface edge (u, v) has 6·volume (fore + aft)·((u − c) × (v − c))·axis, whatever
// the split between fore and aft. A fore tetrahedron (fore, a, b, e) on a link triangle with
// outward normal N keeps N·(a − c) − fore·N·axis of its 6·volume (the aft ones likewise), so
// each distance has its own bound and the two are independent.
struct Placement {
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  double fore = 0, aft = 0;
  bool ok = false;
};

// The axis: the direction itself when every interface edge winds around it, else the nearest
// one found by perceptron steps on the edges' normalised winding vectors (the division stays
// along the direction: the axis is refused when it turns more than ~72 degrees away).
bool find_axis(const Complex& k, CellIndex c, const Scratch& w, const Eigen::Vector3d& dir, Eigen::Vector3d& axis) {
  const Eigen::Vector3d pc = pos(k, c);
  thread_local std::vector<Eigen::Vector3d> g;
  g.clear();
  for (const Simplex& t : w.plan) {
    // t = (fore, v, u, aft) on the interface edge (u, v).
    Eigen::Vector3d x = (pos(k, t[2]) - pc).cross(pos(k, t[1]) - pc);
    const double l = x.norm();
    if (!(l > 0)) return false;
    g.push_back(x / l);
  }
  constexpr double kMargin = 0.02;  // sine of the smallest angle between the axis and an interface plane
  axis = dir;
  for (int iter = 0; iter < 48; ++iter) {
    int worst = -1;
    double least = INFINITY;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double m = g[i].dot(axis);
      if (m < least) least = m, worst = int(i);
    }
    if (least > kMargin) return axis.dot(dir) > 0.3;
    axis = (axis + (2 * kMargin - least) * g[std::size_t(worst)]).normalized();
  }
  return false;
}

Placement place(const Complex& k, CellIndex c, const Scratch& w, const Eigen::Vector3d& dir) {
  Placement p;
  if (!find_axis(k, c, w, dir, p.axis)) return p;
  const Eigen::Vector3d pc = pos(k, c);
  double fore_max = INFINITY, aft_max = INFINITY;
  for (int t = 0; t < int(w.tris.size()); ++t) {
    const LinkTri& x = w.tris[t];
    const Eigen::Vector3d a = pos(k, x.v[0]);
    const Eigen::Vector3d n = (pos(k, x.v[1]) - a).cross(pos(k, x.v[2]) - a);
    const double h = n.dot(a - pc), along = n.dot(p.axis);
    if (w.in_f[t] && along > 0) fore_max = std::min(fore_max, h / along);
    if (!w.in_f[t] && along < 0) aft_max = std::min(aft_max, -h / along);
  }
  // Half of each bound (no new tetrahedron loses more than half its height), and at most the
  // daughter radius: daughters at most 2·r·2^(-1/3) apart, the rest length of their edge.
  const double r_daughter = k.radius(c) * std::cbrt(0.5);
  double reach = r_daughter;
  if (!(reach > 0)) {
    reach = INFINITY;
    for (CellIndex v : w.verts) reach = std::min(reach, 0.5 * (pos(k, v) - pc).norm());
  }
  p.fore = std::min(reach, 0.5 * fore_max);
  p.aft = std::min(reach, 0.5 * aft_max);
  p.ok = std::isfinite(p.fore) && std::isfinite(p.aft) && p.fore > 0 && p.aft > 0;
  return p;
}

// Checks every new tetrahedron at the placement (shortened a few times if one is not well
// shaped) and mutates on the first valid one.
Division realise(Complex& k, CellIndex c, Scratch& w, const Placement& p) {
  const Eigen::Vector3d pc = pos(k, c);
  const double r_daughter = k.radius(c) * std::cbrt(0.5);
  const int n = int(w.tris.size());
  for (double frac : {1.0, 0.5, 0.25, 0.1}) {
    const Eigen::Vector3d pf = pc + frac * p.fore * p.axis, pa = pc - frac * p.aft * p.axis;
    auto at = [&](CellIndex x) -> Eigen::Vector3d { return x == kFore ? pf : x == kAft ? pa : pos(k, x); };
    bool ok = true;
    for (int t = 0; t < n && ok; ++t) {
      const LinkTri& x = w.tris[t];
      ok = well_shaped(w.in_f[t] ? pf : pa, at(x.v[0]), at(x.v[1]), at(x.v[2]));
    }
    for (std::size_t i = 0; i < w.plan.size() && ok; ++i) {
      const Simplex& t = w.plan[i];
      ok = well_shaped(at(t[0]), at(t[1]), at(t[2]), at(t[3]));
    }
    if (!ok) continue;
    // Remove the star, then add the daughters' stars (one batch: see Complex::replace_simplices).
    const CellIndex fore = k.add_cell(pf.data(), r_daughter);
    Eigen::Map<Eigen::Vector3d>(k.position_data(c)) = pa;
    k.set_radius(c, r_daughter);
    w.removed.clear();
    w.added.clear();
    for (int t = 0; t < n; ++t) {
      const LinkTri& x = w.tris[t];
      w.removed.push_back(x.tet);
      w.added.push_back({w.in_f[t] ? fore : c, x.v[0], x.v[1], x.v[2]});
    }
    for (Simplex t : w.plan) {
      for (CellIndex& x : t) x = x == kFore ? fore : x == kAft ? c : x;
      w.added.push_back(t);
    }
    k.replace_simplices(w.removed.data(), w.removed.size(), w.added.data(), w.added.size());
    detail::heavy_validate(k, "divide");
    return {true, fore, c};
  }
  return {};
}

// Divides c with its link already in w (build_link). F sizes are tried by balance (|link|/2
// first, then alternately smaller and larger); the first split whose daughters can sit at
// least half their rest distance apart is taken, else, of the sizes within a quarter of the
// link of balance, the one that separates them most.
Division divide_with(Complex& k, CellIndex c, Scratch& w, const Eigen::Vector3d& direction, Mode mode) {
  if (!(direction.squaredNorm() > 0) || !std::isfinite(direction.squaredNorm())) return {};
  const Eigen::Vector3d dir = direction.normalized();
  score_link(k, c, dir, w);
  grow_start(w);
  const int n = int(w.tris.size());
  const double rest = 2 * k.radius(c) * std::cbrt(0.5);
  int best_f = -1;
  Placement best;
  auto try_size = [&](int f) {
    grow_to(w, f);
    if (f > int(w.order.size()) || !plan_split(w, f, mode)) return false;
    const Placement p = place(k, c, w, dir);
    if (!p.ok) return false;
    if (best_f < 0 || p.fore + p.aft > best.fore + best.aft) best_f = f, best = p;
    return p.fore + p.aft >= 0.35 * rest;
  };
  for (int delta = 0; delta < n; ++delta) {
    const int sizes[2] = {n / 2 - delta, (n + 1) / 2 + delta};
    bool done = false;
    for (int i = 0; i < 2 && !done; ++i) {
      const int f = sizes[i];
      if (f < 1 || (i == 1 && f == sizes[0])) continue;
      done = try_size(f);
    }
    if (done || (best_f >= 0 && 4 * delta > n)) break;
    grow_to(w, (n + 1) / 2 + delta);
    if (n / 2 - delta < 1 && (n + 1) / 2 + delta > int(w.order.size())) break;
  }
  if (best_f < 0) return {};
  if (!plan_split(w, best_f, mode)) return {};  // re-plan the chosen size (always valid: it was)
  return realise(k, c, w, best);
}

}  // namespace

bool on_boundary(const Complex& k, CellIndex c) {
  return k.alive(c) && k.link_shape_3d(c) == Shape::Disk;
}

Eigen::Vector3d boundary_normal(const Complex& k, CellIndex c) {
  Scratch& w = scratch();
  if (!k.alive(c) || !build_link(k, c, w) || !w.boundary) return Eigen::Vector3d::Zero();
  return link_boundary_normal(k, c, w);
}

namespace {

Division along(Complex& k, CellIndex c, Scratch& w, const Eigen::Vector3d& direction) {
  Eigen::Vector3d normal = link_boundary_normal(k, c, w);
  if (normal.squaredNorm() == 0) return {};
  Eigen::Vector3d dir = direction - direction.dot(normal) * normal;  // both daughters stay on the boundary
  if (!(dir.squaredNorm() > 1e-24)) dir = normal.unitOrthogonal();
  return divide_with(k, c, w, dir, Mode::Along);
}

Division away(Complex& k, CellIndex c, Scratch& w, const Eigen::Vector3d& direction) {
  Eigen::Vector3d normal = link_boundary_normal(k, c, w);
  if (normal.squaredNorm() == 0) return {};
  Eigen::Vector3d dir = direction.dot(normal) > 0 ? Eigen::Vector3d(-direction) : direction;  // fore goes inward
  if (!(std::abs(dir.dot(normal)) > 1e-12)) dir = -normal;
  return divide_with(k, c, w, dir, Mode::Away);
}

}  // namespace

Division divide_internal(Complex& k, CellIndex c, const Eigen::Vector3d& dir) {
  Scratch& w = scratch();
  if (!k.alive(c) || !build_link(k, c, w) || w.boundary) return {};
  return divide_with(k, c, w, dir, Mode::Internal);
}

Division divide_boundary_along(Complex& k, CellIndex c, const Eigen::Vector3d& dir) {
  Scratch& w = scratch();
  if (!k.alive(c) || !build_link(k, c, w) || !w.boundary) return {};
  return along(k, c, w, dir);
}

Division divide_boundary_away(Complex& k, CellIndex c, const Eigen::Vector3d& dir) {
  Scratch& w = scratch();
  if (!k.alive(c) || !build_link(k, c, w) || !w.boundary) return {};
  return away(k, c, w, dir);
}

namespace {

Division divide_once(Complex& k, CellIndex c, const Eigen::Vector3d& dir) {
  Scratch& w = scratch();
  if (!k.alive(c) || !build_link(k, c, w)) return {};
  if (!w.boundary) return divide_with(k, c, w, dir, Mode::Internal);
  Eigen::Vector3d normal = link_boundary_normal(k, c, w);
  double along_normal = std::abs(dir.dot(normal));
  double tangential = (dir - dir.dot(normal) * normal).norm();
  // The link survives a failed attempt (nothing changed), so the other kind reuses it.
  if (along_normal > tangential) {
    Division d = away(k, c, w, dir);
    return d.ok ? d : along(k, c, w, dir);
  }
  Division d = along(k, c, w, dir);
  return d.ok ? d : away(k, c, w, dir);
}

}  // namespace

Division divide(Complex& k, CellIndex c, const Eigen::Vector3d& dir) {
  Division d = divide_once(k, c, dir);
  if (d.ok || !k.alive(c) || k.incident(c).size() > 6) return d;
  // A small star (a corner cell in one tetrahedron has a one-triangle link: nothing to split)
  // is first enlarged by a 2-3 flip of a face opposite c, which joins c to the cell beyond it;
  // if the division still fails the flip is undone by the 3-2 flip of that new edge.
  thread_local std::vector<SimplexIndex> star;
  star = k.incident(c);
  for (SimplexIndex s : star) {
    if (!k.simplex_alive(s)) continue;
    const Tri f = detail::opposite_face(k.simplex(s), c);
    SimplexIndex ts[2];
    if (detail::tets_with_face(k, f[0], f[1], f[2], ts) != 2) continue;
    const Simplex& other = k.simplex(ts[0] == s ? ts[1] : ts[0]);
    CellIndex z = kNone;
    for (CellIndex x : other)
      if (x != f[0] && x != f[1] && x != f[2]) z = x;
    if (!flip23(k, f[0], f[1], f[2])) continue;
    d = divide_once(k, c, dir);
    if (d.ok) return d;
    flip32(k, c, z);  // the inverse flip: always valid, it restores the previous tetrahedra
    return d;
  }
  return d;
}

Eigen::Vector3d least_resistance_direction(const Complex& k, CellIndex c) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d pc = pos(k, c);
  for (CellIndex n : k.neighbours(c)) {
    Eigen::Vector3d u = pos(k, n) - pc;
    m += u * u.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  Eigen::Vector3d v = eig.eigenvectors().col(2);  // eigenvalues ascend: col(2) is the longest axis
  for (int i = 0; i < 3; ++i)
    if (v[i] != 0) {
      if (v[i] < 0) v = -v;
      break;
    }
  return v.squaredNorm() > 0 && v.allFinite() ? v : Eigen::Vector3d(1, 0, 0);
}

Division divide(Complex& k, CellIndex c) {
  if (!k.alive(c)) return {};
  return divide(k, c, least_resistance_direction(k, c));
}

}  // namespace sds::topo3d
