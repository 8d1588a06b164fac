// Detector3 on the step's terms: tetrahedra in fixed chunks on a thread pool, and the neighbour
// CSR handed in by the caller (the step's Adjacency3) instead of built from the tetrahedra —
// the same penetrations and contacts, bit for bit, as serially with the detector's own CSR.
#include <catch2/catch.hpp>

#include "../surface/tet_meshes.h"
#include "collision/collision3d.h"
#include "sim/parallel.h"
#include "sim/thread_pool.h"

#include <cmath>

using namespace sds;

namespace {

// Two jittered boxes overlapping at an angle (many cells of each inside the other), of many
// chunks of tetrahedra.
test::TetBody overlapping(unsigned seed) {
  test::TetBody a = test::box_body(18, 14, 10, 1.0, 0.25, seed);
  const test::TetBody b = test::box_body(9, 8, 8, 0.9, 0.25, seed + 100);
  const std::int32_t base = static_cast<std::int32_t>(a.size());
  const double c = std::cos(0.4 * seed), s = std::sin(0.4 * seed);
  for (std::size_t v = 0; v < b.size(); ++v) {
    a.x.push_back(c * b.x[v] - s * b.y[v] + 5);
    a.y.push_back(s * b.x[v] + c * b.y[v] + 3);
    a.z.push_back(b.z[v] + 4.5);
    a.radius.push_back(b.radius[v]);
  }
  for (auto t : b.tets) {
    for (auto& v : t) v += base;
    a.tets.push_back(t);
  }
  test::build_edges(a);
  return a;
}

// The neighbour CSR of the tetrahedra, built independently of the detector.
void neighbour_csr(const test::TetBody& b, std::vector<std::int32_t>& offset, std::vector<std::int32_t>& list) {
  std::vector<std::vector<std::int32_t>> rows(b.size());
  for (const auto& e : b.edges) rows[static_cast<size_t>(e[0])].push_back(e[1]), rows[static_cast<size_t>(e[1])].push_back(e[0]);
  offset.assign(1, 0);
  list.clear();
  for (auto& r : rows) {
    std::sort(r.begin(), r.end());
    list.insert(list.end(), r.begin(), r.end());
    offset.push_back(static_cast<std::int32_t>(list.size()));
  }
}

}  // namespace

TEST_CASE("3D detection on threads with the caller's neighbour CSR equals the serial detector", "[sim3d][collision3d]") {
  ThreadPool pool(2);
  for (unsigned seed : {1u, 2u}) {
    const test::TetBody b = overlapping(seed);
    REQUIRE(b.tets.size() > 4 * kChunkCells);
    std::vector<std::int32_t> offset, list;
    neighbour_csr(b, offset, list);
    collision::Mesh3 own{b.x, b.y, b.z, b.tets};
    collision::Mesh3 given = own;
    given.nbr_offset = offset;
    given.nbr_list = list;
    for (double dense : {8.0, 0.0}) {
      collision::Params3 params;
      params.dense_grid_limit = dense;
      collision::Detector3 serial, threaded;
      threaded.runner = &pool;
      const std::vector<collision::Contact3> expected = serial.detect(own, params);
      const std::vector<std::int32_t> inside = serial.penetrated();
      REQUIRE(expected.size() > 50);  // the comparison is not between empty sets
      for (int repeat = 0; repeat < 2; ++repeat) {  // warm: the chunk lists are reused
        CHECK(threaded.detect(given, params) == expected);
        CHECK(threaded.penetrated() == inside);
        CHECK(threaded.stats().candidate_tests == serial.stats().candidate_tests);
      }
      CHECK(threaded.detect(own, params) == expected);
    }
  }
}

TEST_CASE("3D detection reuses the boundary faces of an unchanged topology version, and only then", "[sim3d][collision3d]") {
  test::TetBody b = overlapping(3);
  collision::Detector3 fresh, cached;
  collision::Mesh3 mesh{b.x, b.y, b.z, b.tets};
  collision::Mesh3 versioned = mesh;
  versioned.topology = 1;
  REQUIRE(cached.detect(versioned) == fresh.detect(mesh));
  REQUIRE_FALSE(fresh.contacts().empty());
  // The same tetrahedra, moved cells (as between resolve rounds): the same contacts as anew.
  for (std::size_t v = 0; v < b.size(); ++v) b.x[v] += 0.05 * std::sin(double(v));
  CHECK(cached.detect(versioned) == fresh.detect(mesh));
  // Other tetrahedra (the first 600 of the large part dropped: another surface, the overlap
  // kept) under a new version: the faces are found anew.
  const std::size_t before = cached.stats().boundary_triangles;
  REQUIRE(before > 0);
  test::TetBody fewer = b;
  fewer.tets.erase(fewer.tets.begin(), fewer.tets.begin() + 600);
  collision::Mesh3 other{fewer.x, fewer.y, fewer.z, fewer.tets};
  collision::Mesh3 other_versioned = other;
  other_versioned.topology = 2;
  CHECK(cached.detect(other_versioned) == fresh.detect(other));
  REQUIRE_FALSE(fresh.contacts().empty());
  CHECK(cached.stats().boundary_triangles == fresh.stats().boundary_triangles);
  CHECK(cached.stats().boundary_triangles != before);
}
