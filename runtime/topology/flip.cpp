// Edge flip (edge exchange); balancing, movement and maintenance built on it are in maintain.cpp.
#include "topology/topology2d.h"

#include "topology/edge_star.h"
#include "topology/heavy_validation.h"

#include <cmath>

namespace sds::topo2d {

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

}  // namespace sds::topo2d
