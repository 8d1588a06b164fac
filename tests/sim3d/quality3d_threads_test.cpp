// improve_quality with its scan on threads (QualityOptions::runner) and without the closing
// summary, as the 3D mesh stage calls it: the same flips, to the same complex, as serially.
#include <catch2/catch.hpp>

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
  std::uniform_real_distribution<double> d(-0.12, 0.12);
  for (CellIndex c : k.cells()) {
    double* p = k.position_data(c);
    const double old[3] = {p[0], p[1], p[2]};
    for (int i = 0; i < 3; ++i) p[i] += d(rng);
    for (SimplexIndex s : k.incident(c))
      if (!(k.signed_volume(s) > 0)) {
        for (int i = 0; i < 3; ++i) p[i] = old[i];
        break;
      }
  }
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
