// Bistellar flips 2-3, 3-2, 4-4: results valid and positively oriented, inverses of each other,
// and refused when they would duplicate an edge or face or make a bad tetrahedron.
#include "helpers.h"

#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <algorithm>
#include <set>

using namespace sds;
using namespace sds::test3d;

namespace {

std::set<std::array<CellIndex, 4>> tet_set(const Complex& k) {
  std::set<std::array<CellIndex, 4>> out;
  for (SimplexIndex s : k.simplices()) {
    std::array<CellIndex, 4> t;
    std::copy(k.simplex(s).begin(), k.simplex(s).end(), t.begin());
    std::sort(t.begin(), t.end());
    out.insert(t);
  }
  return out;
}

}  // namespace

TEST_CASE("2-3 then 3-2 restores the bipyramid", "[runtime3d][flip]") {
  Complex k = bipyramid();
  auto before = tet_set(k);
  REQUIRE(topo3d::flip23(k, 0, 1, 2));
  REQUIRE(k.simplex_count() == 3);
  REQUIRE_VALID(k);
  CHECK(k.adjacent(3, 4));
  CHECK(k.simplices_containing(std::array<CellIndex, 3>{0, 1, 2}.data(), 3).empty());
  REQUIRE(topo3d::flip32(k, 3, 4));
  REQUIRE_VALID(k);
  CHECK(tet_set(k) == before);
  CHECK(!k.adjacent(3, 4));
}

TEST_CASE("flips are refused when they would break an invariant", "[runtime3d][flip]") {
  SECTION("2-3 on a boundary face, 3-2 on a boundary edge") {
    Complex k = bipyramid();
    CHECK(!topo3d::flip23(k, 0, 1, 3));
    CHECK(!topo3d::flip32(k, 0, 1));
    CHECK(k.simplex_count() == 2);
  }
  SECTION("2-3 when the segment between the apexes misses the shared face (non-convex)") {
    Complex k = bipyramid();
    k.pos3(3) = Eigen::Vector3d(3, 0, 0.2);
    k.pos3(4) = Eigen::Vector3d(3, 0, -0.2);
    REQUIRE_VALID(k);
    CHECK(!topo3d::flip23(k, 0, 1, 2));
    CHECK(k.simplex_count() == 2);
    REQUIRE_VALID(k);
  }
  SECTION("3-2 on an edge of four tetrahedra; a degenerate 2-3") {
    Complex k = octahedron_star();
    // Edge (0,5) has four tetrahedra around it, not three: no 3-2.
    CHECK(!topo3d::flip32(k, 0, 5));
    // The face (0,1,2) has apexes 5 and 6, whose segment passes through cell 0, a corner of the
    // face: the new tetrahedra would be flat, so the 2-3 is refused.
    CHECK(!topo3d::flip23(k, 0, 1, 2));
    REQUIRE_VALID(k);
  }
}

TEST_CASE("4-4 on an edge with four tetrahedra", "[runtime3d][flip]") {
  // Edge (5,6) through the centre of a square ring 1..4, with the centre cell removed: build the
  // four tetrahedra around edge (5,6) directly.
  Complex k(3);
  add(k, 0, 0, 0);  // unused slot 0 keeps indices readable; removed below
  add(k, 1, 0, 0), add(k, 0, 1, 0), add(k, -1, 0, 0), add(k, 0, -1, 0);
  add(k, 0, 0, 1), add(k, 0, 0, -1);
  k.remove_cell(0);
  for (int i = 0; i < 4; ++i) add_tet(k, 5, 6, 1 + i, 1 + (i + 1) % 4);
  REQUIRE_VALID(k);
  REQUIRE(topo3d::flip44(k, 5, 6, 1));
  REQUIRE_VALID(k);
  CHECK(!k.adjacent(5, 6));
  CHECK(k.adjacent(1, 3));
  CHECK(k.simplex_count() == 4);
  CHECK(!topo3d::flip44(k, 1, 3, 1));  // 1 is an end of the edge, not on its ring
  REQUIRE(topo3d::flip44(k, 1, 3, 2));  // to the other diagonal
  REQUIRE_VALID(k);
  CHECK(k.adjacent(2, 4));
  REQUIRE(topo3d::flip44(k, 2, 4, 5));  // and back to the original edge
  REQUIRE_VALID(k);
  CHECK(k.adjacent(5, 6));
}

TEST_CASE("flips on an embryo keep it valid; quality maintenance helps", "[runtime3d][flip][quality]") {
  Complex k = mesh3d::sphere(1.0, 400);
  int done = 0;
  for (SimplexIndex s : k.simplices()) {
    if (!k.simplex_alive(s)) continue;
    const Simplex t = k.simplex(s);
    if (topo3d::flip23(k, t[0], t[1], t[2])) {
      ++done;
      std::vector<CellIndex> cells(t.begin(), t.end());
      auto v = k.validate_star(cells.data(), cells.size());
      INFO(joined(v));
      REQUIRE(v.empty());
    }
  }
  CHECK(done > 20);
  REQUIRE_VALID(k);
  topo3d::QualityStats before = topo3d::measure_quality(k);
  topo3d::QualityStats after = topo3d::improve_quality(k);
  REQUIRE_VALID(k);
  INFO("before " << before.min_dihedral_deg << " (" << before.below_threshold << " poor), after "
                 << after.min_dihedral_deg << " (" << after.below_threshold << " poor), flips " << after.flips);
  CHECK(after.flips > 0);
  CHECK(after.below_threshold < before.below_threshold);
  CHECK(after.min_dihedral_deg >= before.min_dihedral_deg);
}

TEST_CASE("repair_inverted removes an inverted tetrahedron by flips", "[runtime3d][flip]") {
  // The bipyramid after 2-3 has three tetrahedra around edge 3-4; pushing cell 0 across the
  // axis inverts one of them, and a 3-2 flip (whose two new tetrahedra are fine) repairs it.
  Complex k = bipyramid();
  REQUIRE(topo3d::flip23(k, 0, 1, 2));
  k.pos3(0) = Eigen::Vector3d(-0.2, 0, 0);
  bool inverted = false;
  for (SimplexIndex s : k.simplices()) inverted |= !(k.signed_volume(s) > 0);
  REQUIRE(inverted);
  CHECK(topo3d::repair_inverted(k) == 0);
  REQUIRE_VALID(k);
}

TEST_CASE("2-2 on a flat boundary, refused where the surface is bent", "[runtime3d][flip]") {
  auto make = [](double lift) {
    Complex k(3);
    add(k, 0, 0, 0);            // a
    add(k, 1, 1, 0);            // b
    add(k, 1, 0, lift);         // x0
    add(k, 0.5, 0.5, 1);        // x1, the apex
    add(k, 0, 1, 0);            // x2
    add_tet(k, 0, 1, 2, 3);
    add_tet(k, 0, 1, 4, 3);
    return k;
  };
  Complex flat = make(0);
  REQUIRE_VALID(flat);
  REQUIRE(topo3d::flip22(flat, 0, 1));
  REQUIRE_VALID(flat);
  CHECK(!flat.adjacent(0, 1));
  CHECK(flat.adjacent(2, 4));
  CHECK(!topo3d::flip22(flat, 3, 2));  // an edge with one tetrahedron: nothing to exchange
  Complex bent = make(0.5);
  REQUIRE_VALID(bent);
  CHECK(!topo3d::flip22(bent, 0, 1));
  CHECK(bent.adjacent(0, 1));
}

TEST_CASE("quality maintenance brings crowded cells down by 3-2 flips", "[runtime3d][quality]") {
  Complex k = mesh3d::sphere(1.5, 1500);
  auto crowded = [&](int limit) {
    int n = 0;
    for (CellIndex c : k.cells()) n += int(k.valence(c)) > limit;
    return n;
  };
  const int limit = 16;
  const int before = crowded(limit);
  REQUIRE(before > 10);
  topo3d::QualityStats q = topo3d::improve_quality(k, {10.0, limit, 4});
  REQUIRE_VALID(k);
  INFO("cells above valence " << limit << ": " << before << " -> " << crowded(limit) << ", flips " << q.flips);
  CHECK(crowded(limit) < before);
  CHECK(q.min_dihedral_deg > 0);
}
