// Mesh maintenance on threads: the chunked scans of maintain() give the serial result exactly
// (same flips in the same order, so the same complex), on a mesh large enough for many chunks.
#include <catch2/catch.hpp>

#include <random>

#include "mesh/embryo.h"
#include "sim/thread_pool.h"
#include "topology/topology2d.h"

using namespace sds;

TEST_CASE("maintain() on threads makes exactly the serial flips", "[runtime][maintain]") {
  // A jittered disk of ~30,000 cells (several 4096-slot chunks), then random nudges that
  // flatten and skew triangles so every maintenance pass has work.
  Complex serial = mesh::disk_embryo(100, 1.0, 0.3, 11);
  REQUIRE(serial.simplex_slots() > 3 * 4096);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nudge(0, 0.12);
  for (CellIndex c : serial.cells()) {
    if (serial.on_boundary(c)) continue;
    double* p = serial.position_data(c);
    const double x = p[0], y = p[1];
    p[0] += nudge(rng), p[1] += nudge(rng);
    for (SimplexIndex s : serial.incident(c))
      if (!(serial.signed_volume(s) > 0)) {  // keep the complex valid: no inverted triangle
        p[0] = x, p[1] = y;
        break;
      }
  }
  Complex threaded = serial, told = serial;
  std::vector<CellIndex> boundary;  // what the step's adjacency knows: maintain() need not look
  for (CellIndex c : serial.cells())
    if (serial.on_boundary(c)) boundary.push_back(c);
  const topo2d::MaintenanceReport a = topo2d::maintain(serial);
  ThreadPool pool(3);
  const topo2d::MaintenanceReport b = topo2d::maintain(threaded, nullptr, nullptr, 0, {}, &pool);
  const topo2d::MaintenanceReport t = topo2d::maintain(told, nullptr, nullptr, 0, {}, &pool, &boundary);
  CHECK(t.flat_flips == a.flat_flips);
  CHECK(t.delaunay_flips == a.delaunay_flips);
  CHECK(t.fold_moves == a.fold_moves);
  CHECK(t.folds_left == a.folds_left);
  for (SimplexIndex s = 0; s < serial.simplex_slots(); ++s) {
    REQUIRE(serial.simplex_alive(s) == told.simplex_alive(s));
    if (serial.simplex_alive(s)) REQUIRE(serial.simplex(s) == told.simplex(s));
  }
  CHECK(a.flat_flips + a.delaunay_flips > 100);
  CHECK(a.flat_flips == b.flat_flips);
  CHECK(a.delaunay_flips == b.delaunay_flips);
  CHECK(a.valence_flips == b.valence_flips);
  REQUIRE(serial.simplex_slots() == threaded.simplex_slots());
  for (SimplexIndex s = 0; s < serial.simplex_slots(); ++s) {
    REQUIRE(serial.simplex_alive(s) == threaded.simplex_alive(s));
    if (serial.simplex_alive(s)) REQUIRE(serial.simplex(s) == threaded.simplex(s));
  }
  CHECK(threaded.validate().empty());
}
