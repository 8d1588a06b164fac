// improve_quality and repair_inverted with their scans on threads, improve_quality without the closing
// summary, as the 3D mesh stage calls them: the same flips, to the same complex, as serially.
#include <catch2/catch.hpp>

#include "jitter.h"
#include "sim/parallel.h"
#include "sim/thread_pool.h"
#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <random>

using namespace sds;

TEST_CASE("improve_quality on threads without the summary flips exactly as serially", "[sim3d][quality]") {
  Complex k = mesh3d::sphere(8.0, 3000);
  REQUIRE(k.simplex_slots() > 2 * kChunkCells);
  // Jitter the cells (keeping every tetrahedron positive) so that there is work for the flips.
  std::mt19937_64 rng(5);
  test::jitter(k, rng, 0.12);
  REQUIRE(k.validate().empty());
  Complex serial = k, threaded = k;
  const topo3d::QualityStats a = topo3d::improve_quality(serial);
  ThreadPool pool(2);
  topo3d::QualityOptions o;
  o.runner = &pool;
  o.summary = false;
  const topo3d::QualityStats b = topo3d::improve_quality(threaded, o);
  REQUIRE(a.flips > 20);  // the comparison has teeth
  CHECK(b.flips == a.flips);
  CHECK(b.passes == a.passes);
  REQUIRE(threaded.simplex_slots() == serial.simplex_slots());
  for (SimplexIndex s = 0; s < serial.simplex_slots(); ++s) {
    REQUIRE(threaded.simplex_alive(s) == serial.simplex_alive(s));
    if (serial.simplex_alive(s)) REQUIRE(threaded.simplex(s) == serial.simplex(s));
  }
  CHECK(threaded.validate().empty());
  CHECK(b.max_valence == 0);  // no summary
  CHECK(a.max_valence > 0);
}

TEST_CASE("repair_inverted on threads makes exactly the serial flips", "[sim3d][quality]") {
  Complex k = mesh3d::sphere(8.0, 3000);
  REQUIRE(k.simplex_slots() > 2 * kChunkCells);
  // Push some interior cells towards a neighbour, past the opposite faces of their stars.
  int inverted = 0;
  const std::vector<CellIndex> cells = k.cells();
  for (std::size_t i = 0; i < cells.size(); i += 37) {
    const CellIndex c = cells[i];
    if (topo3d::on_boundary(k, c)) continue;
    const CellIndex n = k.neighbours(c).front();
    double* p = k.position_data(c);
    const double* q = k.position_data(n);
    for (int d = 0; d < 3; ++d) p[d] += 1.3 * (q[d] - p[d]);
  }
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) inverted += k.simplex_alive(s) && !(k.signed_volume(s) > 0);
  REQUIRE(inverted > 20);
  Complex serial = k, threaded = k;
  ThreadPool pool(2);
  const int left_serial = topo3d::repair_inverted(serial);
  const int left_threaded = topo3d::repair_inverted(threaded, 3, &pool);
  CHECK(left_threaded == left_serial);
  CHECK(left_serial < inverted);  // it did repair some
  REQUIRE(threaded.simplex_slots() == serial.simplex_slots());
  for (SimplexIndex s = 0; s < serial.simplex_slots(); ++s) {
    REQUIRE(threaded.simplex_alive(s) == serial.simplex_alive(s));
    if (serial.simplex_alive(s)) REQUIRE(threaded.simplex(s) == serial.simplex(s));
  }
}
