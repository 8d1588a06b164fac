// 2D topological operations on small hand-made complexes, with exact connectivity checks.
#include "helpers.h"

#include "mesh/embryo.h"
#include "topology/topology2d.h"

using namespace sds;
using namespace sds::test;
namespace t2 = sds::topo2d;

namespace {
Complex square() {  // unit square, diagonal 0-2
  Complex k(2);
  k.add_cell(Eigen::Vector2d(0, 0), 0.5);
  k.add_cell(Eigen::Vector2d(1, 0), 0.5);
  k.add_cell(Eigen::Vector2d(1, 1), 0.5);
  k.add_cell(Eigen::Vector2d(0, 1), 0.5);
  k.add_triangle(0, 1, 2);
  k.add_triangle(0, 2, 3);
  return k;
}
Eigen::Vector2d at_degrees(double d) { return {std::cos(d * M_PI / 180), std::sin(d * M_PI / 180)}; }
}  // namespace

TEST_CASE("flip exchanges the diagonal of a convex quadrilateral", "[runtime][topology][flip]") {
  Complex k = square();
  REQUIRE(t2::flip(k, 0, 2));
  require_valid(k);
  REQUIRE(triangles(k) == std::set<std::vector<CellIndex>>{{0, 1, 3}, {1, 2, 3}});
  REQUIRE_FALSE(k.adjacent(0, 2));
  REQUIRE(t2::flip(k, 3, 1));  // and back
  REQUIRE(triangles(k) == std::set<std::vector<CellIndex>>{{0, 1, 2}, {0, 2, 3}});
}

TEST_CASE("flip refuses boundary edges, duplicate edges and inversions", "[runtime][topology][flip]") {
  SECTION("boundary edge") {
    Complex k = square();
    REQUIRE_FALSE(t2::flip(k, 0, 1));
  }
  SECTION("duplicate edge: a valence-3 interior cell") {
    Complex k = fan(3);
    REQUIRE_FALSE(t2::flip(k, 0, 1));  // would make 2-3, already an edge
    REQUIRE(k.simplex_count() == 3);
  }
  SECTION("non-convex quadrilateral") {
    Complex k(2);
    k.add_cell(Eigen::Vector2d(0, 0), 0.5);
    k.add_cell(Eigen::Vector2d(1, -1), 0.5);
    k.add_cell(Eigen::Vector2d(3, 4), 0.5);
    k.add_cell(Eigen::Vector2d(1, 1), 0.5);
    k.add_triangle(0, 1, 3);
    k.add_triangle(1, 2, 3);
    require_valid(k);
    REQUIRE_FALSE(t2::flip(k, 1, 3));
  }
  SECTION("not an edge") {
    Complex k = fan(6);
    REQUIRE_FALSE(t2::flip(k, 1, 4));
  }
}

TEST_CASE("internal division splits an even star per Figure 21", "[runtime][topology][divide]") {
  Complex k = fan(6);
  auto d = t2::divide_internal(k, 0, at_degrees(10));
  REQUIRE(d.ok);
  require_valid(k);
  REQUIRE(d.aft == 0);
  REQUIRE(k.cell_count() == 8);
  REQUIRE(k.simplex_count() == 8);
  // The direction points between cells 1 (0 deg) and 2 (60 deg): fore gets the three faces
  // 6-1, 1-2, 2-3 centred on it, aft the other three; a = 6, b = 3.
  REQUIRE(k.neighbours(d.fore) == cells_of({1, 2, 3, 6, d.aft}));
  REQUIRE(k.neighbours(d.aft) == cells_of({3, 4, 5, 6, d.fore}));
  REQUIRE(has_triangle(k, 6, d.fore, d.aft));
  REQUIRE(has_triangle(k, 3, d.fore, d.aft));
  REQUIRE_FALSE(k.on_boundary(d.fore));
  REQUIRE_FALSE(k.on_boundary(d.aft));
  Eigen::Vector2d axis = k.pos2(d.fore) - k.pos2(d.aft);
  REQUIRE(axis.normalized().dot(at_degrees(10)) == Approx(1.0));
  REQUIRE(k.radius(d.fore) == Approx(0.5 / std::sqrt(2.0)));
  REQUIRE(k.id(d.fore) == 7);
  REQUIRE(k.id(d.aft) == 0);
}

TEST_CASE("internal division of an odd star gives aft the extra face", "[runtime][topology][divide]") {
  Complex k = fan(5);
  // 30 degrees points into face 1-2 (cells at 0 and 72 degrees), nearer to cell 1: fore gets
  // floor(5/2) = 2 faces, 1-2 and its breadth-first neighbour on that side, 5-1.
  auto d = t2::divide_internal(k, 0, at_degrees(30));
  REQUIRE(d.ok);
  require_valid(k);
  REQUIRE(k.neighbours(d.fore) == cells_of({5, 1, 2, d.aft}));
  REQUIRE(k.neighbours(d.aft).size() == 5);                    // 3 faces
}

TEST_CASE("internal division of a valence-3 cell", "[runtime][topology][divide]") {
  Complex k = fan(3);
  auto d = t2::divide_internal(k, 0, at_degrees(60));  // into face 1-2
  REQUIRE(d.ok);
  require_valid(k);
  REQUIRE(k.neighbours(d.fore) == cells_of({1, 2, d.aft}));
  REQUIRE(k.neighbours(d.aft) == cells_of({1, 2, 3, d.fore}));
}

TEST_CASE("boundary division along the boundary", "[runtime][topology][divide]") {
  Complex k = mesh::rect_embryo(2, 1);  // cells 0 1 2 / 3 4 5
  REQUIRE(k.neighbours(1) == cells_of({0, 2, 4}));
  auto d = t2::divide_boundary_along(k, 1, Eigen::Vector2d(1, 0));
  REQUIRE(d.ok);
  require_valid(k);
  REQUIRE(k.simplex_count() == 5);
  REQUIRE(k.neighbours(d.fore) == cells_of({2, 4, d.aft}));
  REQUIRE(k.neighbours(d.aft) == cells_of({0, 4, d.fore}));
  REQUIRE(has_triangle(k, d.fore, 4, d.aft));
  REQUIRE(k.on_boundary(d.fore));
  REQUIRE(k.on_boundary(d.aft));
  REQUIRE(k.pos2(d.fore).x() > k.pos2(d.aft).x());
}

TEST_CASE("boundary division away from the boundary", "[runtime][topology][divide]") {
  Complex k = mesh::rect_embryo(4, 2);  // bottom row 0..4; cell 2 has neighbours 1, 3, 7 (and 6 or 8)
  std::vector<CellIndex> before = k.neighbours(2);
  auto d = t2::divide_boundary_away(k, 2, Eigen::Vector2d(0, 1));
  REQUIRE(d.ok);
  require_valid(k);
  REQUIRE(k.simplex_count() == 16 + 2);
  REQUIRE_FALSE(k.on_boundary(d.fore));  // fore moved inward, aft stays on the boundary
  REQUIRE(k.on_boundary(d.aft));
  REQUIRE(k.pos2(d.fore).y() > k.pos2(d.aft).y());
  std::vector<CellIndex> all = k.neighbours(d.fore);
  for (CellIndex c : k.neighbours(d.aft)) all.push_back(c);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  before.push_back(d.fore);
  before.push_back(d.aft);
  std::sort(before.begin(), before.end());
  REQUIRE(all == before);  // the mother's neighbours are shared out, nothing else
  REQUIRE(k.adjacent(d.aft, 1));
  REQUIRE(k.adjacent(d.aft, 3));  // the boundary path stays 1 - aft - 3
}

TEST_CASE("divide dispatches on interior and boundary cells", "[runtime][topology][divide]") {
  Complex k = mesh::rect_embryo(4, 2);
  REQUIRE(t2::divide(k, 7, Eigen::Vector2d(1, 0.2)).ok);  // interior
  require_valid(k);
  auto along = t2::divide(k, 2, Eigen::Vector2d(1, 0));
  REQUIRE(along.ok);
  require_valid(k);
  REQUIRE(k.on_boundary(along.fore));
  REQUIRE(k.on_boundary(along.aft));
  auto away = t2::divide(k, 12, Eigen::Vector2d(0.1, -1));  // top row, pointing inward
  REQUIRE(away.ok);
  require_valid(k);
  REQUIRE(k.on_boundary(away.fore) != k.on_boundary(away.aft));
}

TEST_CASE("division without a direction follows the long axis", "[runtime][topology][divide]") {
  Complex k = fan(6);
  for (CellIndex c = 1; c <= 6; ++c) k.pos2(c).x() *= 3;  // stretched along x
  REQUIRE(t2::least_resistance_direction(k, 0).isApprox(Eigen::Vector2d(1, 0)));
  auto d = t2::divide(k, 0);
  REQUIRE(d.ok);
  require_valid(k);
  REQUIRE(std::abs((k.pos2(d.fore) - k.pos2(d.aft)).normalized().x()) == Approx(1.0));
}

TEST_CASE("division refuses dead cells and a zero direction", "[runtime][topology][divide]") {
  Complex k = fan(6);
  REQUIRE_FALSE(t2::divide_internal(k, 0, Eigen::Vector2d(0, 0)).ok);
  REQUIRE_FALSE(t2::divide(k, 42, Eigen::Vector2d(1, 0)).ok);
  REQUIRE(k.cell_count() == 7);
}

TEST_CASE("death of an internal cell by successive edge removal", "[runtime][topology][death]") {
  for (int n : {3, 4, 6, 8}) {
    Complex k = fan(n);
    REQUIRE(t2::kill(k, 0));
    require_valid(k);
    REQUIRE_FALSE(k.alive(0));
    REQUIRE(k.cell_count() == std::size_t(n));
    REQUIRE(k.simplex_count() == std::size_t(n - 2));  // the n-gon, triangulated
    for (CellIndex c = 1; c <= CellIndex(n); ++c) REQUIRE(k.on_boundary(c));
  }
}

TEST_CASE("death of a boundary cell", "[runtime][topology][death]") {
  SECTION("removable directly") {
    Complex k = mesh::rect_embryo(2, 2);  // cell 1 (bottom middle) touches 0, 2 and centre 4
    REQUIRE(t2::kill(k, 1));
    require_valid(k);
    REQUIRE(k.cell_count() == 8);
    REQUIRE(k.simplex_count() == 6);
    REQUIRE(k.on_boundary(4));
  }
  SECTION("a neighbour on the boundary is flipped away first") {
    Complex k = mesh::rect_embryo(3, 1);  // 0 1 2 3 / 4 5 6 7: cell 1's star (0,1,5), (1,2,5)
    k.pos2(1).y() = -0.5;                 // quad 0 1 2 5 convex, so edge 1-5 can flip to 0-2
    REQUIRE(k.on_boundary(5));            // removing 1 now would pinch 5
    REQUIRE(t2::kill(k, 1));
    require_valid(k);
    REQUIRE(k.cell_count() == 7);
    REQUIRE(triangles(k) == std::set<std::vector<CellIndex>>{{0, 4, 5}, {0, 2, 5}, {2, 5, 6}, {2, 3, 7}, {2, 6, 7}});
  }
  SECTION("merged into a boundary neighbour when the pinch cannot be flipped away") {
    Complex k = mesh::rect_embryo(3, 1);  // 0, 1, 2 collinear: the flip of 1-5 would be degenerate
    REQUIRE(t2::kill(k, 1));              // so 1 collapses into 2 (the first end of its link path)
    require_valid(k);
    REQUIRE_FALSE(k.alive(1));
    REQUIRE(triangles(k) == std::set<std::vector<CellIndex>>{{0, 4, 5}, {0, 2, 5}, {2, 5, 6}, {2, 3, 7}, {2, 6, 7}});
  }
  SECTION("refused when a neighbour would dangle") {
    Complex k(2);
    k.add_cell(Eigen::Vector2d(0, 0), 0.5);
    k.add_cell(Eigen::Vector2d(1, 0), 0.5);
    k.add_cell(Eigen::Vector2d(0, 1), 0.5);
    k.add_triangle(0, 1, 2);
    REQUIRE_FALSE(t2::kill(k, 0));
    require_valid(k);
    REQUIRE(k.cell_count() == 3);
  }
  SECTION("a cell in a single triangle") {
    Complex k = square();
    REQUIRE(t2::kill(k, 1));
    require_valid(k);
    REQUIRE(triangles(k) == std::set<std::vector<CellIndex>>{{0, 2, 3}});
  }
}

TEST_CASE("the last cell of a single-cell organism can die", "[runtime][topology][death]") {
  Complex k(2);
  CellIndex c = k.add_cell(Eigen::Vector2d(0, 0), 1);
  REQUIRE(t2::kill(k, c));
  REQUIRE(k.cell_count() == 0);
  require_valid(k);
}

TEST_CASE("balancing flips toward Delaunay", "[runtime][topology][balance]") {
  Complex k(2);  // a thin rhombus split along its long diagonal: not Delaunay
  k.add_cell(Eigen::Vector2d(-2, 0), 0.5);
  k.add_cell(Eigen::Vector2d(0, -0.5), 0.5);
  k.add_cell(Eigen::Vector2d(2, 0), 0.5);
  k.add_cell(Eigen::Vector2d(0, 0.5), 0.5);
  k.add_triangle(0, 1, 2);
  k.add_triangle(0, 2, 3);
  REQUIRE(t2::balance(k) == 1);
  require_valid(k);
  REQUIRE(k.adjacent(1, 3));
  REQUIRE(t2::balance(k) == 0);  // already Delaunay
}
