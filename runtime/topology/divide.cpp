// Cell division in 2D: internal (Figure 21), on the boundary along it (Figure 22) and away
// from it (Figure 23), and the direction of least resistance.
//
// Hot path: every buffer is thread-local scratch reused across divisions (no heap allocation
// once warm), the link is walked once per division, the per-face direction weights are
// computed once and each candidate's score is accumulated incrementally (bit-identical to
// summing it afresh: the same additions in the same order), and candidates are small keys
// whose triangles are only written out for the ones actually tried (the best first; the rest
// are sorted only when the best cannot be realised).
#include "topology/topology2d.h"

#include "topology/heavy_validation.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <vector>

namespace sds::topo2d {
namespace {

// Placeholders for the daughters in a planned triangle.
constexpr CellIndex kFore = kNone - 1;
constexpr CellIndex kAft = kNone - 2;
using Tri = std::array<CellIndex, 3>;

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

Eigen::Vector2d unit(const Eigen::Vector2d& v) {
  double n = v.norm();
  return n > 0 ? Eigen::Vector2d(v / n) : v;
}

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

// Counter-clockwise angle from u to v, in [0, 2pi).
double ccw_angle(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  double a = std::atan2(cross(u, v), u.dot(v));
  return a < 0 ? a + 2 * M_PI : a;
}

// Unit vector from c through the middle of the angular sector from p to q (counter-clockwise).
Eigen::Vector2d sector_middle(const Eigen::Vector2d& c, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
  Eigen::Vector2d e = unit(p - c);
  return rotate(e, 0.5 * ccw_angle(e, unit(q - c)));
}

// A candidate division, ranked by how equal the split is (imbalance, lower first), then by
// how well it follows the direction (score, higher first), then by enumeration order
// (determinism). Arc split (internal, away): fore takes faces [s, s+nf) of the link (mod n
// when closed). Along: daughter P = (sigma > 0 ? fore : aft) takes faces [0, s), Q the rest.
struct Candidate {
  int imbalance;
  int fore_faces;
  double score;
  int order;
  int s, nf, sigma;
};

bool before(const Candidate& a, const Candidate& b) {
  return std::tie(a.imbalance, a.fore_faces, b.score, a.order) < std::tie(b.imbalance, b.fore_faces, a.score, b.order);
}

enum class Split { Arc, Along };

struct Scratch {
  std::vector<CellIndex> ring;   // the mother's link (Complex::link_2d order)
  std::vector<double> weight;    // internal/away: per face, sector middle . dir
  std::vector<double> partial;   // per arc start, the score accumulated so far
  std::vector<Eigen::Vector2d> offset;  // along: unit vectors from the mother to its link
  std::vector<Candidate> cands;
  std::vector<Tri> tris;         // the triangles of the candidate being tried
  std::vector<SimplexIndex> star;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

bool ring_of(const Complex& k, CellIndex c, std::vector<CellIndex>& ring, bool& closed) {
  return k.alive(c) && k.link_2d(c, ring, closed);
}

// The triangles replacing the mother's star for candidate x.
void write_tris(const std::vector<CellIndex>& ring, bool closed, Split split, const Candidate& x, std::vector<Tri>& tris) {
  tris.clear();
  const int n = int(ring.size());
  if (split == Split::Arc) {
    // Fore takes faces [s, s+nf); the split endpoints a = ring[s], b = ring[s+nf] get
    // (a, fore, aft) and (fore, b, aft).
    const int faces = closed ? n : n - 1;
    for (int j = 0; j < faces; ++j) {
      bool fore = closed ? ((j - x.s + n) % n) < x.nf : (j >= x.s && j < x.s + x.nf);
      tris.push_back({fore ? kFore : kAft, ring[j], ring[(j + 1) % n]});
    }
    tris.push_back({ring[x.s], kFore, kAft});
    tris.push_back({kFore, ring[(x.s + x.nf) % n], kAft});
    return;
  }
  // Along: the new triangle is (P, ring[s], Q).
  const int m = n - 1;
  CellIndex p = x.sigma > 0 ? kFore : kAft, q = x.sigma > 0 ? kAft : kFore;
  for (int j = 0; j < m; ++j) tris.push_back({j < x.s ? p : q, ring[j], ring[j + 1]});
  tris.push_back({p, ring[x.s], q});
}

// Tries each placement distance for w.tris; mutates and returns the daughters on the first
// valid one.
Division realise(Complex& k, CellIndex c, Scratch& w, const Eigen::Vector2d& dir, double base, double r_daughter) {
  const Eigen::Vector2d pc = k.pos2(c);
  for (double f : {1.0, 0.5, 0.2, 0.05, 0.01}) {
    const Eigen::Vector2d pf = pc + f * base * dir, pa = pc - f * base * dir;
    auto at = [&](CellIndex x) -> Eigen::Vector2d { return x == kFore ? pf : x == kAft ? pa : Eigen::Vector2d(k.pos2(x)); };
    bool ok = true;
    for (std::size_t i = 0; i < w.tris.size() && ok; ++i) ok = well_shaped(at(w.tris[i][0]), at(w.tris[i][1]), at(w.tris[i][2]));
    if (!ok) continue;
    w.star.assign(k.incident(c).begin(), k.incident(c).end());
    for (SimplexIndex s : w.star) k.remove_simplex(s);
    CellIndex fore = k.add_cell(pf, r_daughter);
    k.pos2(c) = pa;
    k.set_radius(c, r_daughter);
    for (const Tri& t : w.tris) {
      Tri u = t;
      for (CellIndex& x : u) x = x == kFore ? fore : x == kAft ? c : x;
      k.add_triangle(u[0], u[1], u[2]);
    }
    heavy_validate(k, "divide");
    return {true, fore, c};
  }
  return {};
}

// Realises the best candidate of w.cands that can be realised (w.ring is c's link).
Division realise_best(Complex& k, CellIndex c, Scratch& w, bool closed, Split split, const Eigen::Vector2d& dir) {
  auto& cs = w.cands;
  if (cs.empty()) return {};
  const Eigen::Vector2d pc = k.pos2(c);
  const double r_daughter = k.radius(c) / std::sqrt(2.0);
  double nearest = INFINITY;  // the link holds every neighbour
  for (CellIndex n : w.ring) nearest = std::min(nearest, (k.pos2(n) - pc).norm());
  const double base = std::min(r_daughter > 0 ? r_daughter : nearest, 0.45 * nearest);
  std::iter_swap(cs.begin(), std::min_element(cs.begin(), cs.end(), before));
  for (std::size_t i = 0; i < cs.size(); ++i) {
    if (i == 1) std::sort(cs.begin() + 1, cs.end(), before);  // the best failed: rank the rest
    write_tris(w.ring, closed, split, cs[i], w.tris);
    Division d = realise(k, c, w, dir, base, r_daughter);
    if (d.ok) return d;
  }
  return {};
}

// Per link face j (from ring[j] to ring[j+1]), how far its sector points along dir.
void face_weights(const Complex& k, CellIndex c, Scratch& w, int faces, const Eigen::Vector2d& dir) {
  const int n = int(w.ring.size());
  w.weight.resize(std::size_t(faces));
  for (int j = 0; j < faces; ++j)
    w.weight[j] = sector_middle(k.pos2(c), k.pos2(w.ring[j]), k.pos2(w.ring[(j + 1) % n])).dot(dir);
}

Eigen::Vector2d normal_of(const Complex& k, CellIndex c, const std::vector<CellIndex>& ring) {
  return -sector_middle(k.pos2(c), k.pos2(ring.front()), k.pos2(ring.back()));
}

// The bodies of the public operations, with c's link already in w.ring.
Division internal_with(Complex& k, CellIndex c, Scratch& w, const Eigen::Vector2d& direction) {
  Eigen::Vector2d dir = unit(direction);
  if (dir.squaredNorm() == 0) return {};
  const int n = int(w.ring.size());
  face_weights(k, c, w, n, dir);
  w.cands.clear();
  w.partial.assign(std::size_t(n), 0.0);
  for (int nf = 1; nf < n; ++nf)
    for (int s = 0; s < n; ++s) {
      w.partial[s] += w.weight[(s + nf - 1) % n];  // faces s .. s+nf-1, added in that order
      w.cands.push_back({std::abs(2 * nf - n), nf, w.partial[s], int(w.cands.size()), s, nf, 0});
    }
  return realise_best(k, c, w, true, Split::Arc, dir);
}

Division away_with(Complex& k, CellIndex c, Scratch& w, const Eigen::Vector2d& direction) {
  Eigen::Vector2d dir = unit(direction);
  if (dir.squaredNorm() == 0) return {};
  if (dir.dot(normal_of(k, c, w.ring)) > 0) dir = -dir;  // the fore daughter goes inward
  const int m = int(w.ring.size()) - 1;
  face_weights(k, c, w, m, dir);
  w.cands.clear();
  w.partial.assign(std::size_t(m), 0.0);
  for (int nf = 1; nf <= m; ++nf)
    for (int s = 0; s + nf <= m; ++s) {
      w.partial[s] += w.weight[s + nf - 1];
      w.cands.push_back({std::abs(2 * nf - m), 0, w.partial[s], int(w.cands.size()), s, nf, 0});
    }
  return realise_best(k, c, w, false, Split::Arc, dir);
}

Division along_with(Complex& k, CellIndex c, Scratch& w, const Eigen::Vector2d& direction) {
  Eigen::Vector2d normal = normal_of(k, c, w.ring);
  Eigen::Vector2d dir = unit(direction - direction.dot(normal) * normal);  // keep both daughters on the boundary
  if (dir.squaredNorm() == 0) dir = Eigen::Vector2d(-normal.y(), normal.x());
  const int m = int(w.ring.size()) - 1;
  const Eigen::Vector2d pc = k.pos2(c);
  w.offset.resize(std::size_t(m + 1));
  for (int j = 0; j <= m; ++j) w.offset[j] = unit(k.pos2(w.ring[j]) - pc);
  w.cands.clear();
  for (int s = 0; s <= m; ++s)
    for (int sigma : {1, -1}) {
      double score = 0;
      for (int j = 0; j <= m; ++j) {
        double wj = w.offset[j].dot(sigma * dir);
        score += (j < s ? wj : 0) - (j > s ? wj : 0);
      }
      w.cands.push_back({std::abs(2 * s - m), 0, score, int(w.cands.size()), s, 0, sigma});
    }
  return realise_best(k, c, w, false, Split::Along, dir);
}

}  // namespace

Eigen::Vector2d boundary_normal(const Complex& k, CellIndex c) {
  Scratch& w = scratch();
  bool closed;
  if (!ring_of(k, c, w.ring, closed) || closed) return Eigen::Vector2d::Zero();
  return normal_of(k, c, w.ring);
}

Division divide_internal(Complex& k, CellIndex c, const Eigen::Vector2d& direction) {
  Scratch& w = scratch();
  bool closed;
  if (!ring_of(k, c, w.ring, closed) || !closed) return {};
  return internal_with(k, c, w, direction);
}

Division divide_boundary_away(Complex& k, CellIndex c, const Eigen::Vector2d& direction) {
  Scratch& w = scratch();
  bool closed;
  if (!ring_of(k, c, w.ring, closed) || closed) return {};
  return away_with(k, c, w, direction);
}

Division divide_boundary_along(Complex& k, CellIndex c, const Eigen::Vector2d& direction) {
  Scratch& w = scratch();
  bool closed;
  if (!ring_of(k, c, w.ring, closed) || closed) return {};
  return along_with(k, c, w, direction);
}

Division divide(Complex& k, CellIndex c, const Eigen::Vector2d& dir) {
  Scratch& w = scratch();
  bool closed;
  if (!ring_of(k, c, w.ring, closed)) return {};
  if (closed) return internal_with(k, c, w, dir);
  // A failed attempt changes nothing, so the fallback reuses the link.
  Eigen::Vector2d normal = normal_of(k, c, w.ring);
  Eigen::Vector2d tangent(-normal.y(), normal.x());
  if (std::abs(dir.dot(normal)) > std::abs(dir.dot(tangent))) {
    Division d = away_with(k, c, w, dir);
    return d.ok ? d : along_with(k, c, w, dir);
  }
  Division d = along_with(k, c, w, dir);
  return d.ok ? d : away_with(k, c, w, dir);
}

Eigen::Vector2d least_resistance_direction(const Complex& k, CellIndex c) {
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  for (CellIndex n : k.neighbours(c)) {
    Eigen::Vector2d u = k.pos2(n) - k.pos2(c);
    m += u * u.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);
  Eigen::Vector2d v = eig.eigenvectors().col(1);  // eigenvalues ascend: col(1) is the longest axis
  if (v.x() < 0 || (v.x() == 0 && v.y() < 0)) v = -v;
  return v.squaredNorm() > 0 ? v : Eigen::Vector2d(1, 0);
}

Division divide(Complex& k, CellIndex c) {
  if (!k.alive(c)) return {};
  return divide(k, c, least_resistance_direction(k, c));
}

}  // namespace sds::topo2d
