// Mesh maintenance on threads: the chunked scans of maintain() give the serial result exactly
// (same flips in the same order, so the same complex), on a mesh large enough for many chunks.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "mesh/embryo.h"
#include "sim/thread_pool.h"
#include "topology/topology2d.h"

using namespace sds;

namespace {

// Moves every interior cell by a normal deviate of `sigma` per axis, unless that would
// invert one of its triangles (the complex stays valid).
void nudge_interior(Complex& k, std::uint64_t seed, double sigma) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nudge(0, sigma);
  for (CellIndex c : k.cells()) {
    if (k.on_boundary(c)) continue;
    double* p = k.position_data(c);
    const double x = p[0], y = p[1];
    p[0] += nudge(rng), p[1] += nudge(rng);
    for (SimplexIndex s : k.incident(c))
      if (!(k.signed_volume(s) > 0)) {
        p[0] = x, p[1] = y;
        break;
      }
  }
}

}  // namespace

TEST_CASE("maintain() on threads makes exactly the serial flips", "[runtime][maintain]") {
  // A jittered disk of ~30,000 cells (several 4096-slot chunks), then random nudges that
  // flatten and skew triangles so every maintenance pass has work.
  Complex serial = mesh::disk_embryo(100, 1.0, 0.3, 11);
  REQUIRE(serial.simplex_slots() > 3 * 4096);
  nudge_interior(serial, 3, 0.12);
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

TEST_CASE("After maintain() every interior edge is Delaunay or may not be flipped", "[runtime][maintain]") {
  // Lawson's pass skips the queued edges its parallel screen cleared unless a flip touched
  // them; an edge skipped that should not have been would be left non-Delaunay here.
  Complex k = mesh::disk_embryo(60, 1.0, 0.3, 5);
  nudge_interior(k, 8, 0.15);
  ThreadPool pool(2);
  const topo2d::MaintenanceReport r = topo2d::maintain(k, nullptr, nullptr, 0, {}, &pool);
  REQUIRE(r.delaunay_flips > 50);
  const topo2d::ValenceBounds vb;
  auto angle = [&](CellIndex at, CellIndex u, CellIndex v) {
    const Eigen::Vector2d a = k.pos2(u) - k.pos2(at), b = k.pos2(v) - k.pos2(at);
    return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
  };
  int interior_edges = 0, kept_by_bounds = 0, left_flippable = 0;
  for (SimplexIndex s : k.simplices()) {
    const Simplex& t = k.simplex(s);
    for (int i = 0; i < 3; ++i) {
      const CellIndex a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
      // The other triangle (b, a, d) on edge ab, if any.
      CellIndex d = kNone;
      for (SimplexIndex o : k.incident(a)) {
        const Simplex& u = k.simplex(o);
        for (int j = 0; j < 3; ++j)
          if (u[j] == b && u[(j + 1) % 3] == a) d = u[(j + 2) % 3];
      }
      if (d == kNone || a > b) continue;  // boundary edge, or seen from its other triangle
      ++interior_edges;
      if (angle(c, a, b) + angle(d, a, b) <= M_PI + 1e-9) continue;
      bool ba, bb, bc, bd;
      const int va = topo2d::valence_of(k, a, &ba), vbb = topo2d::valence_of(k, b, &bb);
      const int vc = topo2d::valence_of(k, c, &bc), vd = topo2d::valence_of(k, d, &bd);
      const bool flippable = va - 1 >= (ba ? vb.min_boundary : vb.min_interior) &&
                             vbb - 1 >= (bb ? vb.min_boundary : vb.min_interior) &&
                             vc + 1 <= (bc ? vb.max_boundary : vb.max_interior) &&
                             vd + 1 <= (bd ? vb.max_boundary : vb.max_interior);
      ++(flippable ? left_flippable : kept_by_bounds);
    }
  }
  // Lawson's pass with valence bounds may leave an edge it could flip now: one refused by the
  // bounds earlier, whose neighbours' valences changed later (it is not queued again). On this
  // disk the serial Lawson over every queued edge left 4 such edges of ~33,000 (and so does the
  // screened one); a Lawson pass that skips the queued edges makes no flips (REQUIRE above).
  INFO(interior_edges << " interior edges, " << left_flippable << " left non-Delaunay and flippable, "
                      << kept_by_bounds << " kept by the valence bounds");
  CHECK(interior_edges > 10000);
  CHECK(left_flippable <= 10);
  CHECK(kept_by_bounds < interior_edges / 100);
}
