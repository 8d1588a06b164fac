// Adjacency3::build after flips takes the unchanged cells' neighbour rows from the build before:
// every array must be what a fresh build of the same complex gives, whatever changed in between
// (quality flips, a division, a death, a complex put back from a copy, nothing at all).
#include <catch2/catch.hpp>

#include "jitter.h"
#include "sim/adjacency3d.h"
#include "sim/parallel.h"
#include "sim/thread_pool.h"
#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <random>

using namespace sds;

namespace {

void require_same(const Adjacency& a, const Adjacency3& a3, const Adjacency& b, const Adjacency3& b3) {
  REQUIRE(a.live == b.live);
  REQUIRE(a.compact_of == b.compact_of);
  REQUIRE(a.row_start == b.row_start);
  REQUIRE(a.neighbour == b.neighbour);
  REQUIRE(a.edges == b.edges);
  REQUIRE(a.cell_edges == b.cell_edges);
  REQUIRE(a.on_boundary == b.on_boundary);
  REQUIRE(a.max_valence == b.max_valence);
  REQUIRE(a3.tets == b3.tets);
  REQUIRE(a3.tet_slot == b3.tet_slot);
  REQUIRE(a3.tet_start == b3.tet_start);
  REQUIRE(a3.cell_tets == b3.cell_tets);
}

// Every incidence's places (when there are any) name its tetrahedron's other corners, in
// increasing corner order, in the cell's row.
void require_places(const Adjacency& a, const Adjacency3& a3) {
  if (a3.tet_offsets.empty()) return;
  REQUIRE(a3.tet_offsets.size() == a3.cell_tets.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < a.cells(); ++i)
    for (std::int32_t e = a3.tet_start[i]; e < a3.tet_start[i + 1]; ++e) {
      const std::int32_t item = a3.cell_tets[static_cast<std::size_t>(e)];
      const auto& t = a3.tets[static_cast<std::size_t>(item / 4)];
      int q = 0;
      for (int v = 0; v < 4; ++v) {
        if (v == item % 4) continue;
        const std::int32_t at = a.row_start[i] + a3.tet_offsets[static_cast<std::size_t>(e)][static_cast<std::size_t>(q++)];
        wrong += at >= a.row_start[i + 1] || a.neighbour[static_cast<std::size_t>(at)] != t[static_cast<std::size_t>(v)];
      }
      wrong += a3.tet_offsets[static_cast<std::size_t>(e)][3] != 0;
    }
  REQUIRE(wrong == 0);
}

}  // namespace

TEST_CASE("Adjacency3 rebuilt after flips reuses the unchanged rows and equals a fresh build", "[sim3d]") {
  Complex k = mesh3d::sphere(8.5, 5000);
  REQUIRE(k.cell_count() > kChunkCells);  // rows taken from two chunks' lists
  ThreadPool pool(2);
  std::mt19937_64 rng(11);
  Adjacency a;
  Adjacency3 a3;
  a3.build(k, a, &pool);
  CHECK(a3.reused_rows == 0);  // nothing to take them from
  auto check = [&](const char* what) {
    INFO(what);
    a3.build(k, a, &pool);
    Adjacency b;
    Adjacency3 b3;
    b3.build(k, b);
    require_same(a, a3, b, b3);
    require_places(a, a3);
  };

  check("nothing changed");
  CHECK(a3.reused_rows == a.cells());
  CHECK(a3.tet_offsets.size() == a3.cell_tets.size());  // looked up (the first build had none)

  for (int round = 0; round < 3; ++round) {
    test::jitter(k, rng, 0.04);
    const topo3d::QualityStats q = topo3d::improve_quality(k);
    REQUIRE(q.flips > 10);  // rows to recompute
    REQUIRE(k.validate().empty());
    check("quality flips");
    // A few rows changed; the rest were reused (and were right, or the comparison fails).
    CHECK(a3.reused_rows < a.cells());
    CHECK(a3.reused_rows > a.cells() / 2);
    CHECK(a3.tet_offsets.size() == a3.cell_tets.size());  // most taken from the last build
  }

  // A complex put back from a copy taken before flips: the rows are compared by content.
  Complex before = k;
  test::jitter(k, rng, 0.04);
  REQUIRE(topo3d::improve_quality(k).flips > 10);
  check("flips");
  k = before;
  check("the copy before the flips put back");
  CHECK(a3.reused_rows < a.cells());

  // New and freed cells renumber the live cells: everything is rebuilt.
  const std::vector<CellIndex> cells = k.cells();
  REQUIRE(topo3d::divide(k, cells[100], Eigen::Vector3d(1, 0, 0)).ok);
  check("a division");
  CHECK(a3.reused_rows == 0);
  CHECK(a3.tet_offsets.empty());
  topo3d::improve_quality(k);  // whatever it flips: the next build starts from the division's
  check("after the division");
  REQUIRE(topo3d::kill(k, cells[2000]));
  check("a death");
  CHECK(a3.reused_rows == 0);
  test::jitter(k, rng, 0.04);
  REQUIRE(topo3d::improve_quality(k).flips > 10);
  check("flips after the death");
  CHECK(a3.reused_rows > a.cells() / 2);
}
