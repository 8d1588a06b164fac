// Division in 3D: internal, along and away from the boundary, without a direction; daughters
// at half volume on either side of the mother along the direction, every result valid.
#include "helpers.h"

#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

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
    // Along the cell's own outward normal (turned inward), so that the split and the check below
    // use the same direction (the cell is only near the pole: its normal is not +y).
    topo3d::Division d = topo3d::divide(k, c, n);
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

namespace {

std::uint64_t lcg(std::uint64_t& s) { return s = s * 6364136223846793005ull + 1442695040888963407ull; }
double uniform(std::uint64_t& s) { return double(lcg(s) >> 11) / double(1ull << 53); }
Eigen::Vector3d random_direction(std::uint64_t& s) {
  Eigen::Vector3d d;
  do d = Eigen::Vector3d(uniform(s) - 0.5, uniform(s) - 0.5, uniform(s) - 0.5);
  while (d.squaredNorm() < 1e-4 || d.squaredNorm() > 0.25);
  return d.normalized();
}

// A sphere embryo, then (rounds > 0) half its cells divided in random directions and a quality
// pass, per round: crowded and irregular stars like a grown tissue's (without physics).
Complex grown_sphere(int rounds) {
  Complex k = mesh3d::sphere(2.5, 300);
  std::uint64_t s = 7;
  for (int r = 0; r < rounds; ++r) {
    for (CellIndex c : k.cells())
      if (uniform(s) < 0.5) topo3d::divide(k, c, random_direction(s));
    topo3d::improve_quality(k);
    topo3d::smooth(k, 2);
    topo3d::improve_quality(k);
  }
  REQUIRE_VALID(k);
  return k;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::size_t(q * double(v.size() - 1))];
}

}  // namespace

// Spec §5 step 4: the daughters are placed along the division direction. They sit on a line
// through the mother (turned from the direction only as far as the new tetrahedra need), each
// as far as its own tetrahedra allow, up to the daughter radius: the rest length of their edge
// when both reach it.
TEST_CASE("daughters are separated along the direction", "[runtime3d][divide]") {
  for (int rounds : {0, 1, 2}) {
    const Complex embryo = grown_sphere(rounds);
    std::uint64_t s = 42;
    std::vector<double> apart;  // (fore − aft)·dir / r_mother
    long refused = 0, attempts = 0, fell_back = 0;
    for (CellIndex c : embryo.cells()) {
      Complex k = embryo;
      const Eigen::Vector3d dir = random_direction(s);
      const double r0 = k.radius(c);
      const bool boundary = topo3d::on_boundary(k, c);
      const Eigen::Vector3d n = topo3d::boundary_normal(k, c);
      // Boundary cells: along the tangent plane (so the direction is the one used).
      const Eigen::Vector3d d = boundary ? Eigen::Vector3d((dir - dir.dot(n) * n).normalized()) : dir;
      ++attempts;
      const topo3d::Division r = topo3d::divide(k, c, d);
      if (!r.ok) {
        ++refused;
        continue;
      }
      if (boundary && !(topo3d::on_boundary(k, r.fore) && topo3d::on_boundary(k, r.aft))) {
        ++fell_back;  // divided away from the boundary instead
        continue;
      }
      apart.push_back((at(k, r.fore) - at(k, r.aft)).dot(d) / r0);
      CellIndex both[2] = {r.fore, r.aft};
      REQUIRE(k.validate_star(both, 2).empty());
    }
    INFO("rounds " << rounds << ": " << refused << " of " << attempts << " refused, " << fell_back
                   << " along the boundary divided away; separation / r: 1% "
                   << quantile(apart, 0.01) << ", 5% " << quantile(apart, 0.05) << ", median " << quantile(apart, 0.5));
    CHECK(refused == 0);
    CHECK(fell_back * 100 <= attempts);
    // Every pair apart along the direction; 95% at least half the mother's radius (the rest
    // length is 1.59 of it); half at least the radius.
    CHECK(quantile(apart, 0.0) > 0.1);
    CHECK(quantile(apart, 0.05) > 0.5);
    CHECK(quantile(apart, 0.5) > 1.0);
  }
}

// Issue #5's "away from the boundary": a boundary cell dividing along its normal leaves one
// daughter on the surface and puts the other inside, below it, whatever the star (also when
// every tetrahedron of the star has a face on the boundary: F may then take triangles on the
// link's boundary, whose boundary faces pass to the aft daughter).
TEST_CASE("a boundary cell dividing along its normal puts a daughter inside", "[runtime3d][divide]") {
  for (int rounds : {0, 1}) {
    const Complex embryo = grown_sphere(rounds);
    long asked = 0, inside = 0;
    for (CellIndex c : embryo.cells()) {
      if (!topo3d::on_boundary(embryo, c)) continue;
      Complex k = embryo;
      const Eigen::Vector3d n = topo3d::boundary_normal(k, c);
      ++asked;
      const topo3d::Division d = topo3d::divide(k, c, n);  // outward: turned inward
      if (!d.ok) continue;
      CellIndex both[2] = {d.fore, d.aft};
      REQUIRE(k.validate_star(both, 2).empty());
      const bool fore_in = k.link_shape_3d(d.fore) == Shape::Sphere, aft_out = k.link_shape_3d(d.aft) == Shape::Disk;
      inside += fore_in && aft_out && (at(k, d.aft) - at(k, d.fore)).dot(n) > 0.25 * embryo.radius(c);
    }
    INFO("rounds " << rounds << ": " << inside << " of " << asked << " boundary cells put a daughter inside");
    CHECK(inside == asked);
  }
}

namespace {

// A complex saved as text: a comment line, "cells tetrahedra", then x y z radius per cell and
// the tetrahedra's cell indices.
Complex load_mesh(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::string comment;
  std::getline(in, comment);
  std::size_t cells = 0, tets = 0;
  in >> cells >> tets;
  Complex k(3);
  for (std::size_t i = 0; i < cells; ++i) {
    double p[3], r;
    in >> p[0] >> p[1] >> p[2] >> r;
    k.add_cell(p, r);
  }
  for (std::size_t i = 0; i < tets; ++i) {
    Simplex s;
    for (CellIndex& x : s) in >> x;
    k.add_simplex(s);
  }
  REQUIRE(in.good());
  REQUIRE_VALID(k);
  return k;
}

}  // namespace

// A complex shaped by physics (examples/limb.genome at step 600: thin stars, about three
// tetrahedra per cell, flattened by the springs), where the previous division refused 3% of
// interior divisions in random directions (and, in the run itself, 40 of 58 along grad(Fgf8))
// and put the daughter inside in only 61% of divisions along the outward normal.
TEST_CASE("divisions on a complex shaped by physics are not refused", "[runtime3d][divide]") {
  const Complex embryo = load_mesh(SDS_RUNTIME3D_SOURCE_DIR "/data/limb_step600.mesh");
  std::uint64_t s = 1;
  long interior = 0, interior_ok = 0, along = 0, along_ok = 0, away = 0, away_inside = 0;
  for (CellIndex c : embryo.cells())
    for (int rep = 0; rep < 4; ++rep) {
      Complex k = embryo;
      const bool boundary = topo3d::on_boundary(k, c);
      const Eigen::Vector3d n = topo3d::boundary_normal(k, c);
      const bool outward = boundary && rep % 2;
      const Eigen::Vector3d dir = outward ? n : random_direction(s);
      const topo3d::Division d = topo3d::divide(k, c, dir);
      if (d.ok) {
        CellIndex both[2] = {d.fore, d.aft};
        REQUIRE(k.validate_star(both, 2).empty());
      }
      if (!boundary) ++interior, interior_ok += d.ok;
      else if (!outward) ++along, along_ok += d.ok;
      else ++away, away_inside += d.ok && topo3d::on_boundary(k, d.aft) && !topo3d::on_boundary(k, d.fore);
    }
  INFO("interior " << interior_ok << " of " << interior << ", boundary (random directions) " << along_ok << " of "
                   << along << ", outward: a daughter inside in " << away_inside << " of " << away);
  CHECK(interior_ok == interior);
  CHECK(along_ok == along);
  CHECK(away_inside >= away * 95 / 100);
}
