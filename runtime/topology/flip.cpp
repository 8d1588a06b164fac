// Edge flip (edge exchange) and the Delaunay balancing pass built on it.
#include "topology/topology2d.h"

#include "topology/heavy_validation.h"

#include <cmath>

namespace sds::topo2d {
namespace {

struct EdgeStar {
  SimplexIndex t1 = kNone, t2 = kNone;  // (a,b,c) and (b,a,d) in counter-clockwise order
  CellIndex c = kNone, d = kNone;
};

// The two triangles on edge ab, or false if ab is not an interior edge.
bool edge_star(const Complex& k, CellIndex a, CellIndex b, EdgeStar& e) {
  if (!k.alive(a) || !k.alive(b) || a == b) return false;
  CellIndex face[2] = {a, b};
  auto ts = k.simplices_containing(face, 2);
  if (ts.size() != 2) return false;
  for (SimplexIndex s : ts) {
    const Simplex& t = k.simplex(s);
    int i = t[0] == a ? 0 : t[1] == a ? 1 : 2;
    if (t[(i + 1) % 3] == b) e.t1 = s, e.c = t[(i + 2) % 3];
    else e.t2 = s, e.d = t[(i + 1) % 3];
  }
  return e.t1 != kNone && e.t2 != kNone;
}

double angle_at(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
  Eigen::Vector2d u = q - p, v = r - p;
  return std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v));
}

}  // namespace

bool well_shaped(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  Eigen::Vector2d u = b - a, v = c - a;
  double area = 0.5 * (u.x() * v.y() - u.y() * v.x());
  double l2 = std::max({u.squaredNorm(), v.squaredNorm(), (c - b).squaredNorm()});
  return area > kMinRelativeArea * l2 && std::isfinite(area);
}

bool can_flip(const Complex& k, CellIndex a, CellIndex b) {
  EdgeStar e;
  if (!edge_star(k, a, b, e)) return false;
  if (e.c == e.d || k.adjacent(e.c, e.d)) return false;
  return well_shaped(k.pos2(a), k.pos2(e.d), k.pos2(e.c)) && well_shaped(k.pos2(e.d), k.pos2(b), k.pos2(e.c));
}

bool flip(Complex& k, CellIndex a, CellIndex b) {
  if (!can_flip(k, a, b)) return false;
  EdgeStar e;
  edge_star(k, a, b, e);
  k.remove_simplex(e.t1);
  k.remove_simplex(e.t2);
  k.add_triangle(a, e.d, e.c);
  k.add_triangle(e.d, b, e.c);
  heavy_validate(k, "flip");
  return true;
}

int balance(Complex& k, int max_passes) {
  int flips = 0;
  for (int pass = 0; pass < max_passes; ++pass) {
    int before = flips;
    for (SimplexIndex s : k.simplices()) {
      for (int i = 0; i < 3; ++i) {
        if (!k.simplex_alive(s)) break;
        Simplex t = k.simplex(s);
        CellIndex a = t[i], b = t[(i + 1) % 3];
        if (a > b) continue;  // each interior edge once, from the triangle where it runs a -> b
        EdgeStar e;
        if (!edge_star(k, a, b, e)) continue;
        double alpha = angle_at(k.pos2(e.c), k.pos2(a), k.pos2(b));
        double beta = angle_at(k.pos2(e.d), k.pos2(a), k.pos2(b));
        if (alpha + beta > M_PI + 1e-9 && flip(k, a, b)) ++flips;
      }
    }
    if (flips == before) break;
  }
  return flips;
}

}  // namespace sds::topo2d
