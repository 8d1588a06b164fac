// The complex: storage, incidence, links, and validate() catching every broken invariant.
#include "helpers.h"

#include "mesh/embryo.h"

using namespace sds;
using namespace sds::test;

TEST_CASE("cells get stable ids and freed slots are recycled", "[runtime][complex]") {
  Complex k(2);
  CellIndex a = k.add_cell(Eigen::Vector2d(0, 0), 1);
  CellIndex b = k.add_cell(Eigen::Vector2d(1, 0), 1);
  REQUIRE(k.id(a) == 0);
  REQUIRE(k.id(b) == 1);
  k.remove_cell(a);
  REQUIRE(k.cell_count() == 1);
  CellIndex c = k.add_cell(Eigen::Vector2d(2, 0), 1);
  REQUIRE(c == a);         // the slot is reused
  REQUIRE(k.id(c) == 2);   // the id is not
  REQUIRE(k.pos2(c).x() == 2);
  REQUIRE(k.positions().cols() == 2);
}

TEST_CASE("incidence, neighbours, links and boundary of a fan", "[runtime][complex]") {
  Complex k = fan(6);
  require_valid(k);
  REQUIRE(k.incident(0).size() == 6);
  REQUIRE(k.neighbours(0) == cells_of({1, 2, 3, 4, 5, 6}));
  REQUIRE(k.neighbours(1) == cells_of({0, 2, 6}));
  std::vector<CellIndex> ring;
  bool closed;
  REQUIRE(k.link_2d(0, ring, closed));
  REQUIRE(closed);
  REQUIRE(ring.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) REQUIRE(ring[(i + 1) % 6] == ring[i] % 6 + 1);  // counter-clockwise
  REQUIRE(k.link_2d(1, ring, closed));
  REQUIRE_FALSE(closed);
  REQUIRE(ring == std::vector<CellIndex>{2, 0, 6});
  REQUIRE_FALSE(k.on_boundary(0));
  REQUIRE(k.on_boundary(3));
  k.remove_simplex(k.incident(0)[0]);
  REQUIRE(k.simplex_count() == 5);
  REQUIRE(k.on_boundary(0));
}

TEST_CASE("embryos are valid", "[runtime][complex][mesh]") {
  for (double jitter : {0.0, 0.25}) {
    Complex r = mesh::rect_embryo(5, 4, 1.0, jitter, 7);
    require_valid(r);
    REQUIRE(r.cell_count() == 30);
    REQUIRE(r.simplex_count() == 40);
    Complex d = mesh::disk_embryo(4, 1.0, jitter, 7);
    require_valid(d);
    REQUIRE(d.cell_count() == 1 + 6 + 12 + 18 + 24);
    REQUIRE(d.simplex_count() == 6 * 16);  // 6 k^2 triangles in k rings
    int boundary = 0;
    for (CellIndex c : d.cells()) boundary += d.on_boundary(c);
    REQUIRE(boundary == 24);
  }
}

TEST_CASE("validate() accepts the empty complex and a single cell", "[runtime][complex][validate]") {
  Complex k(2);
  require_valid(k);
  k.add_cell(Eigen::Vector2d(0, 0), 1);
  require_valid(k);
}

TEST_CASE("validate() catches a simplex with a repeated cell", "[runtime][complex][validate]") {
  Complex k = fan(3);
  k.add_triangle(1, 1, 2);
  REQUIRE(reports(k, "repeats cell 1"));
}

TEST_CASE("validate() catches a simplex naming a dead cell", "[runtime][complex][validate]") {
  Complex k = fan(3);
  k.remove_cell(2);
  REQUIRE(reports(k, "references dead or missing cell 2"));
}

TEST_CASE("validate() catches an edge in three triangles", "[runtime][complex][validate]") {
  Complex k(2);
  k.add_cell(Eigen::Vector2d(0, 0), 1);
  k.add_cell(Eigen::Vector2d(1, 0), 1);
  for (double y : {1.0, 2.0, 3.0}) k.add_cell(Eigen::Vector2d(0.5, y), 1);
  for (CellIndex c : {2, 3, 4}) k.add_triangle(0, 1, c);
  REQUIRE(reports(k, "edge (0 1) belongs to 3 simplices"));
}

TEST_CASE("validate() catches inconsistently oriented neighbours", "[runtime][complex][validate]") {
  Complex k(2);
  k.add_cell(Eigen::Vector2d(0, 0), 1);
  k.add_cell(Eigen::Vector2d(1, 0), 1);
  k.add_cell(Eigen::Vector2d(0.5, 1), 1);
  k.add_cell(Eigen::Vector2d(0.5, 2), 1);
  k.add_triangle(0, 1, 2);
  k.add_triangle(0, 1, 3);  // overlaps the first: both positive, edge 0->1 used twice
  REQUIRE(reports(k, "inconsistent orientation"));
}

TEST_CASE("validate() catches a negatively oriented triangle", "[runtime][complex][validate]") {
  Complex k = fan(3);
  require_valid(k);
  k.pos2(0) = Eigen::Vector2d(2, 0);  // move the centre outside: one triangle flips over
  REQUIRE(reports(k, "is not positively oriented"));
}

TEST_CASE("validate() catches a link that is two paths (a bow tie)", "[runtime][complex][validate]") {
  Complex k(2);
  k.add_cell(Eigen::Vector2d(0, 0), 1);
  k.add_cell(Eigen::Vector2d(1, -1), 1);
  k.add_cell(Eigen::Vector2d(1, 1), 1);
  k.add_cell(Eigen::Vector2d(-1, 1), 1);
  k.add_cell(Eigen::Vector2d(-1, -1), 1);
  k.add_triangle(0, 1, 2);
  k.add_triangle(0, 3, 4);
  auto v = k.validate();
  REQUIRE(v.size() == 1);
  REQUIRE(reports(k, "the link of cell 0 (id 0) is not a single cycle or a single path"));
}

TEST_CASE("validate() catches incidence that does not match the simplices", "[runtime][complex][validate]") {
  Complex k(2);
  k.add_cell(Eigen::Vector2d(0, 0), 1);
  k.add_cell(Eigen::Vector2d(1, 0), 1);
  k.add_cell(Eigen::Vector2d(0, 1), 1);
  SimplexIndex s = k.add_triangle(0, 1, 2);
  require_valid(k);
  SECTION("a simplex missing from a cell's list (adjacency no longer symmetric)") {
    k.incidence_for_testing(2).clear();
    REQUIRE(reports(k, "incidence does not list it"));
    REQUIRE(reports(k, "adjacency is not symmetric"));
  }
  SECTION("a cell listing a simplex that does not contain it") {
    k.add_cell(Eigen::Vector2d(5, 5), 1);
    k.incidence_for_testing(3).push_back(s);
    REQUIRE(reports(k, "cell 3 (id 3) lists simplex 0 that does not contain it"));
  }
  SECTION("a simplex listed twice") {
    k.incidence_for_testing(1).push_back(s);
    REQUIRE(reports(k, "lists simplex 0 twice"));
  }
}

TEST_CASE("validate() catches a dangling cell", "[runtime][complex][validate]") {
  Complex k = fan(3);
  k.add_cell(Eigen::Vector2d(9, 9), 1);
  REQUIRE(k.validate().size() == 1);
  REQUIRE(reports(k, "cell 4 (id 4) is dangling"));
}

TEST_CASE("the dimension-generic parts hold tetrahedra", "[runtime][complex][3d]") {
  Complex k(3);
  auto add = [&](double x, double y, double z) {
    double p[3] = {x, y, z};
    return k.add_cell(p, 0.5);
  };
  add(0, 0, 0), add(1, 0, 0), add(0, 1, 0), add(0, 0, 1);
  k.add_simplex({0, 1, 2, 3});
  REQUIRE(k.signed_volume(0) == Approx(1.0 / 6));
  require_valid(k);
  add(0, 0, -1);
  SECTION("two tetrahedra on a face, consistently oriented") {
    k.add_simplex({0, 2, 1, 4});
    REQUIRE(k.signed_volume(1) == Approx(1.0 / 6));
    require_valid(k);
    REQUIRE(k.neighbours(0) == cells_of({1, 2, 3, 4}));
  }
  SECTION("inverted, inconsistent, and a face in three tetrahedra") {
    k.add_simplex({0, 1, 2, 4});  // negative volume, and shares face 012 with the same orientation
    REQUIRE(reports(k, "is not positively oriented"));
    REQUIRE(reports(k, "face (0 1 2) is shared by"));
    add(0.2, 0.2, 2);
    k.add_simplex({0, 1, 2, 5});
    REQUIRE(reports(k, "face (0 1 2) belongs to 3 simplices"));
  }
}
