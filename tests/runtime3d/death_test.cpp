// Death in 3D (flips to four neighbours, then 4-1; boundary death; collapse fallback) and
// movement by flips.
#include "helpers.h"

#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

using namespace sds;
using namespace sds::test3d;
using Shape = Complex::LinkShape;

TEST_CASE("an interior cell with four neighbours dies by a 4-1 flip", "[runtime3d][death]") {
  Complex k(3);
  add(k, 0, 0, 0);
  add(k, 1, 1, 1), add(k, 1, -1, -1), add(k, -1, 1, -1), add(k, -1, -1, 1);
  add_tet(k, 0, 1, 2, 3), add_tet(k, 0, 1, 2, 4), add_tet(k, 0, 1, 3, 4), add_tet(k, 0, 2, 3, 4);
  REQUIRE_VALID(k);
  REQUIRE(k.link_shape_3d(0) == Shape::Sphere);
  REQUIRE(topo3d::kill(k, 0));
  REQUIRE_VALID(k);
  CHECK(k.cell_count() == 4);
  CHECK(k.simplex_count() == 1);
}

TEST_CASE("the octahedron's centre dies: flips bring it to four neighbours first", "[runtime3d][death]") {
  Complex k = octahedron_star();
  k.pos3(0) = Eigen::Vector3d(0.05, 0.03, 0.02);  // off-centre, so the flips are not degenerate
  REQUIRE_VALID(k);
  REQUIRE(topo3d::kill(k, 0));
  REQUIRE_VALID(k);
  CHECK(!k.alive(0));
  CHECK(k.cell_count() == 6);
}

TEST_CASE("interior and boundary cells of embryos die, the complex stays valid", "[runtime3d][death]") {
  Complex k = mesh3d::sphere(1.5, 800);
  int interior = 0, boundary = 0, tried_interior = 0, tried_boundary = 0;
  for (CellIndex c : k.cells()) {
    if (!k.alive(c) || c % 3) continue;
    bool on_boundary = k.link_shape_3d(c) == Shape::Disk;
    std::vector<CellIndex> nbrs = k.neighbours(c);
    (on_boundary ? tried_boundary : tried_interior)++;
    if (!topo3d::kill(k, c)) continue;
    (on_boundary ? boundary : interior)++;
    REQUIRE(!k.alive(c));
    auto v = k.validate_star(nbrs.data(), nbrs.size());
    INFO(joined(v));
    REQUIRE(v.empty());
  }
  REQUIRE_VALID(k);
  INFO("interior " << interior << "/" << tried_interior << ", boundary " << boundary << "/" << tried_boundary);
  CHECK(interior >= tried_interior * 9 / 10);
  CHECK(boundary >= tried_boundary * 8 / 10);
}

TEST_CASE("move: small moves keep the star, larger ones exchange neighbours", "[runtime3d][move]") {
  Complex k = mesh3d::sphere(1.5, 600);
  CellIndex c = 0;
  double best = 1e9;
  for (CellIndex x : k.cells())
    if (Eigen::Vector3d(k.position_data(x)).norm() < best) best = Eigen::Vector3d(k.position_data(x)).norm(), c = x;
  const Eigen::Vector3d p0(k.position_data(c));
  auto before = k.neighbours(c);
  double moved = topo3d::move(k, c, Eigen::Vector3d(1, 0, 0), 0.01 * k.radius(c));
  CHECK(moved == Approx(0.01 * k.radius(c)));
  CHECK(k.neighbours(c) == before);
  REQUIRE_VALID(k);
  // Walk across the ball: the cell keeps moving, by flips where the star would invert.
  double total = 0;
  for (int i = 0; i < 40; ++i) total += topo3d::move(k, c, Eigen::Vector3d(1, 0, 0), 0.5 * k.radius(c));
  REQUIRE_VALID(k);
  CHECK(total > 2 * k.radius(c));
  CHECK(Eigen::Vector3d(k.position_data(c)).x() > p0.x() + 2 * k.radius(c));
  CHECK(k.neighbours(c) != before);
}
