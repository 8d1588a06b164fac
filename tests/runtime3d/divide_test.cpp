// Division in 3D: internal, along and away from the boundary, without a direction; daughters
// at half volume on either side of the mother along the direction, every result valid.
#include "helpers.h"

#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <cmath>

using namespace sds;
using namespace sds::test3d;
using Shape = Complex::LinkShape;

namespace {

// The interior cell nearest the centre, and the boundary cell nearest the +x pole.
CellIndex central_cell(const Complex& k) {
  CellIndex best = kNone;
  for (CellIndex c : k.cells())
    if (best == kNone || Eigen::Vector3d(k.position_data(c)).norm() < Eigen::Vector3d(k.position_data(best)).norm())
      best = c;
  return best;
}

CellIndex pole_cell(const Complex& k, const Eigen::Vector3d& axis) {
  CellIndex best = kNone;
  for (CellIndex c : k.cells())
    if (best == kNone || Eigen::Vector3d(k.position_data(c)).dot(axis) > Eigen::Vector3d(k.position_data(best)).dot(axis))
      best = c;
  return best;
}

Eigen::Vector3d at(const Complex& k, CellIndex c) { return Eigen::Vector3d(k.position_data(c)); }

// Mean offset of c's neighbours from the mother's former position.
Eigen::Vector3d neighbourhood_centre(const Complex& k, CellIndex c, const Eigen::Vector3d& p0) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  auto n = k.neighbours(c);
  for (CellIndex x : n) m += at(k, x) - p0;
  return m / double(n.size());
}

void check_division(Complex& k, const topo3d::Division& d, const Eigen::Vector3d& p0, double r0,
                    const Eigen::Vector3d& dir) {
  REQUIRE(d.ok);
  REQUIRE_VALID(k);
  CHECK(k.radius(d.fore) == Approx(r0 * std::cbrt(0.5)));
  CHECK(k.radius(d.aft) == Approx(r0 * std::cbrt(0.5)));
  CHECK((at(k, d.fore) - p0).dot(dir) > 0);
  CHECK((at(k, d.aft) - p0).dot(dir) < 0);
  CHECK(k.adjacent(d.fore, d.aft));
  // The fore daughter got the link triangles on the +dir side.
  CHECK(neighbourhood_centre(k, d.fore, p0).dot(dir) > neighbourhood_centre(k, d.aft, p0).dot(dir));
}

}  // namespace

TEST_CASE("internal division splits the star across the direction", "[runtime3d][divide]") {
  for (Eigen::Vector3d dir : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 2, -3).normalized()}) {
    Complex k = mesh3d::sphere(1.5, 600);
    CellIndex c = central_cell(k);
    REQUIRE(k.link_shape_3d(c) == Shape::Sphere);
    const Eigen::Vector3d p0 = at(k, c);
    const double r0 = k.radius(c);
    const std::size_t cells = k.cell_count(), tets = k.incident(c).size();
    topo3d::Division d = topo3d::divide_internal(k, c, dir);
    check_division(k, d, p0, r0, dir);
    CHECK(k.cell_count() == cells + 1);
    CHECK(d.aft == c);
    CHECK(k.link_shape_3d(d.fore) == Shape::Sphere);
    CHECK(k.link_shape_3d(d.aft) == Shape::Sphere);
    // As equal as possible: the two daughters' link triangles from the mother differ by little.
    long fore_only = 0, aft_only = 0;
    for (SimplexIndex s : k.incident(d.fore)) fore_only += !std::count(k.simplex(s).begin(), k.simplex(s).end(), d.aft);
    for (SimplexIndex s : k.incident(d.aft)) aft_only += !std::count(k.simplex(s).begin(), k.simplex(s).end(), d.fore);
    CHECK(fore_only + aft_only == long(tets));
    CHECK(std::abs(fore_only - aft_only) <= 2);
  }
}

TEST_CASE("boundary division along and away from the boundary", "[runtime3d][divide]") {
  SECTION("along: both daughters stay on the boundary") {
    Complex k = mesh3d::sphere(1.5, 600);
    CellIndex c = pole_cell(k, {1, 0, 0});
    REQUIRE(k.link_shape_3d(c) == Shape::Disk);
    Eigen::Vector3d p0 = at(k, c);
    double r0 = k.radius(c);
    Eigen::Vector3d n = topo3d::boundary_normal(k, c);
    CHECK(n.x() > 0.8);
    topo3d::Division d = topo3d::divide(k, c, Eigen::Vector3d(0, 0, 1));
    Eigen::Vector3d t = Eigen::Vector3d(0, 0, 1) - n.z() * n;
    check_division(k, d, p0, r0, t.normalized());
    CHECK(k.link_shape_3d(d.fore) == Shape::Disk);
    CHECK(k.link_shape_3d(d.aft) == Shape::Disk);
  }
  SECTION("away: the fore daughter goes inside") {
    Complex k = mesh3d::sphere(1.5, 600);
    // A boundary cell near the +y pole with a rich link (a cell with four tetrahedra has no
    // link triangle away from the boundary, and can only divide along it).
    CellIndex c = kNone;
    for (CellIndex x : k.cells())
      if (topo3d::on_boundary(k, x) && at(k, x).y() > 1.2 && (c == kNone || k.incident(x).size() > k.incident(c).size()))
        c = x;
    REQUIRE(c != kNone);
    REQUIRE(k.incident(c).size() >= 10);
    Eigen::Vector3d p0 = at(k, c);
    double r0 = k.radius(c);
    Eigen::Vector3d n = topo3d::boundary_normal(k, c);
    topo3d::Division d = topo3d::divide(k, c, Eigen::Vector3d(0, 1, 0));  // outward: turned inward
    check_division(k, d, p0, r0, -n);
    CHECK(k.link_shape_3d(d.fore) == Shape::Sphere);
    CHECK(k.link_shape_3d(d.aft) == Shape::Disk);
  }
}

TEST_CASE("division without a direction follows the longest axis of the neighbourhood", "[runtime3d][divide]") {
  Complex k = mesh3d::sphere(1.5, 600);
  for (CellIndex c : k.cells()) k.pos3(c).x() *= 3;  // stretched along x
  CellIndex c = central_cell(k);
  Eigen::Vector3d dir = topo3d::least_resistance_direction(k, c);
  CHECK(std::abs(dir.x()) > 0.9);
  CHECK(dir.x() > 0);
  Eigen::Vector3d p0 = at(k, c);
  double r0 = k.radius(c);
  topo3d::Division d = topo3d::divide(k, c);
  check_division(k, d, p0, r0, dir);
}

TEST_CASE("many divisions in random directions stay valid", "[runtime3d][divide]") {
  Complex k = mesh3d::box(2, 2, 2, 300);
  std::uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  int ok = 0;
  const int tries = 2000;
  for (int i = 0; i < tries; ++i) {
    auto cells = k.cells();
    CellIndex c = cells[std::size_t(next() * cells.size())];
    Eigen::Vector3d dir(next() - 0.5, next() - 0.5, next() - 0.5);
    topo3d::Division d = topo3d::divide(k, c, dir);
    if (!d.ok) continue;
    ++ok;
    CellIndex both[2] = {d.fore, d.aft};
    auto v = k.validate_star(both, 2);
    INFO(joined(v));
    REQUIRE(v.empty());
  }
  REQUIRE_VALID(k);
  CHECK(ok > tries * 9 / 10);
}
