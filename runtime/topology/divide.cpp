// Cell division in 2D: internal (Figure 21), on the boundary along it (Figure 22) and away
// from it (Figure 23), and the direction of least resistance.
#include "topology/topology2d.h"

#include "topology/heavy_validation.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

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

// A candidate division: the triangles replacing the mother's star, ranked by how equal the
// split is (imbalance, lower first), then by how well it follows the direction (score).
struct Plan {
  std::vector<Tri> tris;
  int imbalance;
  int fore_faces;
  double score;
  int order;  // enumeration order, the final tie-break (determinism)
};

bool plan_before(const Plan& a, const Plan& b) {
  return std::tie(a.imbalance, a.fore_faces, b.score, a.order) < std::tie(b.imbalance, b.fore_faces, a.score, b.order);
}

// Tries each placement distance; mutates and returns the daughters on the first valid one.
Division realise(Complex& k, CellIndex c, const std::vector<Tri>& tris, const Eigen::Vector2d& dir) {
  const Eigen::Vector2d pc = k.pos2(c);
  const double r_daughter = k.radius(c) / std::sqrt(2.0);
  double nearest = INFINITY;
  for (CellIndex n : k.neighbours(c)) nearest = std::min(nearest, (k.pos2(n) - pc).norm());
  const double base = std::min(r_daughter > 0 ? r_daughter : nearest, 0.45 * nearest);
  for (double f : {1.0, 0.5, 0.2, 0.05, 0.01}) {
    Eigen::Vector2d pf = pc + f * base * dir, pa = pc - f * base * dir;
    auto at = [&](CellIndex x) -> Eigen::Vector2d { return x == kFore ? pf : x == kAft ? pa : Eigen::Vector2d(k.pos2(x)); };
    bool ok = true;
    for (const Tri& t : tris) ok = ok && well_shaped(at(t[0]), at(t[1]), at(t[2]));
    if (!ok) continue;
    std::vector<SimplexIndex> star = k.incident(c);
    for (SimplexIndex s : star) k.remove_simplex(s);
    CellIndex fore = k.add_cell(pf, r_daughter);
    k.pos2(c) = pa;
    k.set_radius(c, r_daughter);
    for (const Tri& t : tris) {
      Tri u = t;
      for (CellIndex& x : u) x = x == kFore ? fore : x == kAft ? c : x;
      k.add_triangle(u[0], u[1], u[2]);
    }
    heavy_validate(k, "divide");
    return {true, fore, c};
  }
  return {};
}

Division realise_best(Complex& k, CellIndex c, std::vector<Plan>& plans, const Eigen::Vector2d& dir) {
  std::sort(plans.begin(), plans.end(), plan_before);
  for (const Plan& p : plans) {
    Division d = realise(k, c, p.tris, dir);
    if (d.ok) return d;
  }
  return {};
}

// Fore takes faces [s, s+nf) of the link (mod n when closed); the rest go to aft; the split
// endpoints a = ring[s], b = ring[s+nf] get (a, fore, aft) and (fore, b, aft).
std::vector<Tri> arc_split(const std::vector<CellIndex>& ring, bool closed, int s, int nf) {
  const int n = int(ring.size());
  const int faces = closed ? n : n - 1;
  std::vector<Tri> tris;
  for (int j = 0; j < faces; ++j) {
    bool fore = closed ? ((j - s + n) % n) < nf : (j >= s && j < s + nf);
    tris.push_back({fore ? kFore : kAft, ring[j], ring[(j + 1) % n]});
  }
  tris.push_back({ring[s], kFore, kAft});
  tris.push_back({kFore, ring[(s + nf) % n], kAft});
  return tris;
}

double arc_score(const Complex& k, CellIndex c, const std::vector<CellIndex>& ring, bool closed, int s, int nf,
                 const Eigen::Vector2d& dir) {
  const int n = int(ring.size());
  double score = 0;
  for (int i = 0; i < nf; ++i) {
    int j = closed ? (s + i) % n : s + i;
    score += sector_middle(k.pos2(c), k.pos2(ring[j]), k.pos2(ring[(j + 1) % n])).dot(dir);
  }
  return score;
}

bool ring_of(const Complex& k, CellIndex c, std::vector<CellIndex>& ring, bool& closed) {
  return k.alive(c) && k.link_2d(c, ring, closed);
}

}  // namespace

Eigen::Vector2d boundary_normal(const Complex& k, CellIndex c) {
  std::vector<CellIndex> ring;
  bool closed;
  if (!ring_of(k, c, ring, closed) || closed) return Eigen::Vector2d::Zero();
  return -sector_middle(k.pos2(c), k.pos2(ring.front()), k.pos2(ring.back()));
}

Division divide_internal(Complex& k, CellIndex c, const Eigen::Vector2d& direction) {
  std::vector<CellIndex> ring;
  bool closed;
  Eigen::Vector2d dir = unit(direction);
  if (!ring_of(k, c, ring, closed) || !closed || dir.squaredNorm() == 0) return {};
  const int n = int(ring.size());
  std::vector<Plan> plans;
  for (int nf = 1; nf < n; ++nf)
    for (int s = 0; s < n; ++s)
      plans.push_back({arc_split(ring, true, s, nf), std::abs(2 * nf - n), nf, arc_score(k, c, ring, true, s, nf, dir),
                       int(plans.size())});
  return realise_best(k, c, plans, dir);
}

Division divide_boundary_away(Complex& k, CellIndex c, const Eigen::Vector2d& direction) {
  std::vector<CellIndex> ring;
  bool closed;
  Eigen::Vector2d dir = unit(direction);
  if (!ring_of(k, c, ring, closed) || closed || dir.squaredNorm() == 0) return {};
  if (dir.dot(boundary_normal(k, c)) > 0) dir = -dir;  // the fore daughter goes inward
  const int m = int(ring.size()) - 1;
  std::vector<Plan> plans;
  for (int nf = 1; nf <= m; ++nf)
    for (int s = 0; s + nf <= m; ++s)
      plans.push_back({arc_split(ring, false, s, nf), std::abs(2 * nf - m), 0, arc_score(k, c, ring, false, s, nf, dir),
                       int(plans.size())});
  return realise_best(k, c, plans, dir);
}

Division divide_boundary_along(Complex& k, CellIndex c, const Eigen::Vector2d& direction) {
  std::vector<CellIndex> ring;
  bool closed;
  if (!ring_of(k, c, ring, closed) || closed) return {};
  Eigen::Vector2d normal = boundary_normal(k, c);
  Eigen::Vector2d dir = unit(direction - direction.dot(normal) * normal);  // keep both daughters on the boundary
  if (dir.squaredNorm() == 0) dir = Eigen::Vector2d(-normal.y(), normal.x());
  const int m = int(ring.size()) - 1;
  const Eigen::Vector2d pc = k.pos2(c);
  std::vector<Plan> plans;
  for (int s = 0; s <= m; ++s)
    for (int sigma : {1, -1}) {
      // Daughter P takes faces [0, s) and Q faces [s, m); the new triangle is (P, ring[s], Q).
      CellIndex p = sigma > 0 ? kFore : kAft, q = sigma > 0 ? kAft : kFore;
      std::vector<Tri> tris;
      for (int j = 0; j < m; ++j) tris.push_back({j < s ? p : q, ring[j], ring[j + 1]});
      tris.push_back({p, ring[s], q});
      double score = 0;
      for (int j = 0; j <= m; ++j) {
        double w = unit(k.pos2(ring[j]) - pc).dot(sigma * dir);
        score += (j < s ? w : 0) - (j > s ? w : 0);
      }
      plans.push_back({std::move(tris), std::abs(2 * s - m), 0, score, int(plans.size())});
    }
  return realise_best(k, c, plans, dir);
}

Division divide(Complex& k, CellIndex c, const Eigen::Vector2d& dir) {
  std::vector<CellIndex> ring;
  bool closed;
  if (!ring_of(k, c, ring, closed)) return {};
  if (closed) return divide_internal(k, c, dir);
  Eigen::Vector2d normal = boundary_normal(k, c);
  Eigen::Vector2d tangent(-normal.y(), normal.x());
  if (std::abs(dir.dot(normal)) > std::abs(dir.dot(tangent))) {
    Division d = divide_boundary_away(k, c, dir);
    return d.ok ? d : divide_boundary_along(k, c, dir);
  }
  Division d = divide_boundary_along(k, c, dir);
  return d.ok ? d : divide_boundary_away(k, c, dir);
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
