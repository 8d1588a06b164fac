// Collision detection and response (spec §5 step 5): the spatial hash finds exactly the
// penetrating boundary cells (checked against an O(n²) reference), adjacent parts and meshes
// at rest give no contacts, the response separates the parts and conserves momentum, and the
// contact list does not depend on input order or the hash's cell size.
#include <catch2/catch.hpp>

#include "meshes.h"
#include "sim/thread_pool.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <random>
#include <set>

extern std::atomic<long> g_allocations;

using namespace sds;
using collision::Contact;
using collision::Detector;
using collision::Params;
using test::Body;

namespace {

Body two_squares(double dx, double dy) {
  Body m;
  test::add_grid(m, 5, 5, 1.0, 0, 0);
  test::add_grid(m, 5, 5, 1.0, dx, dy);
  return m;
}

std::set<std::int32_t> vertices_of(const std::vector<Contact>& cs) {
  std::set<std::int32_t> s;
  for (const auto& c : cs) s.insert(c.vertex);
  return s;
}

// The hash's contacts equal the reference's: same vertices, edges, kinds and distances.
void check_against_reference(const Body& m, const Params& p, std::size_t* compared = nullptr) {
  Detector det;
  const auto& got = det.detect(m.mesh(), p);
  const auto want = test::brute_force(m, p);
  REQUIRE(got.size() == want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    INFO("contact " << i << " vertex " << want[i].vertex);
    CHECK(got[i].vertex == want[i].vertex);
    CHECK(got[i].a == want[i].a);
    CHECK(got[i].b == want[i].b);
    CHECK(got[i].inside == want[i].inside);
    double t;
    const double d = test::segment_distance(m.x[got[i].vertex], m.y[got[i].vertex], m.x[got[i].a], m.y[got[i].a],
                                            m.x[got[i].b], m.y[got[i].b], t);
    CHECK(d == Approx(want[i].distance).margin(1e-12));
    CHECK(got[i].t == Approx(t).margin(1e-12));
    CHECK(std::hypot(got[i].nx, got[i].ny) == Approx(1.0));
    CHECK(got[i].depth > 0);
  }
  if (compared) *compared += got.size();
}

std::array<double, 4> momentum(const Body& m, const std::vector<double>& vx, const std::vector<double>& vy,
                               const std::vector<double>& mass) {
  std::array<double, 4> s{0, 0, 0, 0};
  for (int i = 0; i < m.size(); ++i) {
    s[0] += mass[i] * m.x[i];
    s[1] += mass[i] * m.y[i];
    s[2] += mass[i] * vx[i];
    s[3] += mass[i] * vy[i];
  }
  return s;
}

}  // namespace

TEST_CASE("two squares pushed into each other: exactly the penetrating cells", "[collision]") {
  Body m = two_squares(3.5, 0.3);  // B's left column overlaps A's right column by 0.5
  Detector det;
  const auto& cs = det.detect(m.mesh());
  // A's right column at y = 1..4 lies inside B; B's left column at y = 0.3..3.3 inside A.
  CHECK(vertices_of(cs) == std::set<std::int32_t>{9, 14, 19, 24, 25, 30, 35, 40});
  for (const auto& c : cs) CHECK(c.inside);
  // A's cell (4, 1): the closest boundary of B is B's left side (cells 25–30), 0.5 away.
  const Contact& c9 = cs[0];
  CHECK(c9.vertex == 9);
  CHECK((c9.a == 25 && c9.b == 30));
  CHECK(c9.t == Approx(0.7));
  CHECK(c9.nx == Approx(-1.0));
  CHECK(c9.ny == Approx(0.0).margin(1e-12));
  CHECK(c9.depth == Approx(0.5 + 0.25));  // distance + tolerance (radius 0.5 × 0.5)
  check_against_reference(m, {});
}

TEST_CASE("no contacts at rest or between adjacent parts", "[collision]") {
  Detector det;
  SECTION("two squares a cell apart") { CHECK(det.detect(two_squares(5.0, 0.3).mesh()).empty()); }
  SECTION("a jittered square") {
    Body m;
    test::add_grid(m, 12, 9, 1.0, 0, 0, 0.3, 0.3, 7);
    CHECK(det.detect(m.mesh()).empty());
  }
  SECTION("a U-shaped strip at rest") {
    Body m = test::u_strip(1.0, 1.0, 6.0, 0.5);
    CHECK(det.detect(m.mesh()).empty());
    check_against_reference(m, {});
  }
  SECTION("a square squeezed to a fifth of its width: neighbours close, none non-adjacent") {
    Body m;
    test::add_grid(m, 8, 8, 1.0, 0, 0);
    for (double& x : m.x) x *= 0.2;
    CHECK(det.detect(m.mesh()).empty());
  }
  SECTION("a boundary cell folded into its own neighbours' triangles") {
    Body m;
    test::add_grid(m, 5, 5, 1.0, 0, 0);
    m.y[2] = 1.3;  // cell (2, 0) pushed past its neighbour (2, 1): a local fold, the mesh stage's job
    m.x[2] = 2.2;
    CHECK(det.detect(m.mesh()).empty());
    check_against_reference(m, {});
  }
}

TEST_CASE("a U-shaped strip whose arms are pressed together", "[collision]") {
  Body m = test::u_strip(1.0, 1.0, 6.0, 0.5);  // the arms' inner sides at x = ±0.5
  test::press(m, 2.0, 0.1625);                 // they cross above y ≈ 5.08, by 0.3 at the top
  Detector det;
  const auto cs = det.detect(m.mesh());
  REQUIRE(!cs.empty());
  std::set<int> parts;
  int inside = 0;
  for (const auto& c : cs) {
    parts.insert(m.part[c.vertex]);
    inside += c.inside;
    CHECK(m.y[c.vertex] > 4.5);                    // only the pressed tops touch
    CHECK(m.part[c.a] != m.part[c.vertex]);        // against the other arm
    CHECK(std::abs(m.x[c.vertex]) < 0.5);          // inner row only
  }
  CHECK(parts == std::set<int>{0, 1});
  CHECK(inside >= 4);
  check_against_reference(m, {});
  CHECK(test::cross_part_penetrations(m) > 0);

  const int iterations = collision::resolve(det, m.mesh(), m.x, m.y, {}, {}, {});
  CHECK(iterations >= 1);
  CHECK(test::cross_part_penetrations(m) == 0);
  for (const auto& c : det.detect(m.mesh())) CHECK(!c.inside);
  std::printf("U strip: %zu contacts (%d inside), separated after %d detect+apply iterations\n", cs.size(), inside,
              iterations);
}

TEST_CASE("the response separates two squares and conserves momentum", "[collision]") {
  Body m = two_squares(3.5, 0.3);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1), um(0.5, 2.0);
  std::vector<double> vx(m.size()), vy(m.size()), mass(m.size());
  for (int i = 0; i < m.size(); ++i) vx[i] = u(rng), vy[i] = u(rng), mass[i] = um(rng);
  const auto before = momentum(m, vx, vy, mass);
  Detector det;
  const auto cs = det.detect(m.mesh());
  REQUIRE(cs.size() == 8);
  collision::apply(cs, m.x, m.y, vx, vy, mass);
  const auto after = momentum(m, vx, vy, mass);
  for (int k = 0; k < 4; ++k) CHECK(after[k] == Approx(before[k]).margin(1e-12));
  const int iterations = collision::resolve(det, m.mesh(), m.x, m.y, vx, vy, mass);
  CHECK(test::cross_part_penetrations(m) == 0);
  const auto final_ = momentum(m, vx, vy, mass);
  for (int k = 0; k < 4; ++k) CHECK(final_[k] == Approx(before[k]).margin(1e-12));
  std::printf("two squares: 8 contacts, separated after 1 + %d iterations\n", iterations);
}

TEST_CASE("one contact: the vertex leaves by its depth and stops approaching", "[collision]") {
  // A narrow triangle pointing down, its apex (0.7, 1.9) 0.1 inside the top of a square.
  Body m;
  test::add_grid(m, 3, 3, 1.0, 0, 0);
  const std::int32_t base = m.size();
  for (auto [px, py] : {std::pair{0.7, 1.9}, {0.9, 2.9}, {0.5, 2.9}})
    m.x.push_back(px), m.y.push_back(py), m.radius.push_back(0.5), m.part.push_back(1);
  m.triangles.push_back({base, base + 1, base + 2});
  m.boundary = test::boundary_of(m.triangles);
  std::vector<double> vx(m.size(), 0), vy(m.size(), 0), mass(m.size(), 1);
  vy[base] = -2;  // approaching
  Detector det;
  const auto cs = det.detect(m.mesh());
  REQUIRE(cs.size() == 1);
  const Contact c = cs[0];
  CHECK(c.vertex == base);
  CHECK((c.a == 6 && c.b == 7));
  CHECK(c.inside);
  CHECK(c.t == Approx(0.7));
  CHECK(c.ny == Approx(1.0));
  CHECK(c.depth == Approx(0.1 + 0.25));
  collision::apply(cs, m.x, m.y, vx, vy, mass);
  // Separation along the normal grew by the depth: the cell now sits the tolerance above.
  const double edge_y = 0.3 * m.y[6] + 0.7 * m.y[7];
  CHECK(m.y[base] - edge_y == Approx(0.25));
  CHECK(m.y[base] > 2.0);
  const double vn = vy[base] - (0.3 * vy[6] + 0.7 * vy[7]);
  CHECK(vn == Approx(0.0).margin(1e-12));
  CHECK(vy[base] + vy[6] + vy[7] == Approx(-2.0));  // momentum
  // At most a sliver left: the edge tilted as its endpoints moved unequally (linearised at t).
  for (const auto& k : det.detect(m.mesh())) CHECK(k.depth < 0.01);
}

TEST_CASE("contacts do not depend on edge or triangle order or the hash's cell size", "[collision]") {
  Body m = two_squares(3.4, 0.25);
  Body u = test::u_strip(1.0, 1.0, 6.0, 0.5);
  test::press(u, 2.0, 0.2);
  for (Body* body : {&m, &u}) {
    Detector det;
    const std::vector<Contact> ref = det.detect(body->mesh());
    REQUIRE(!ref.empty());
    auto same = [&](const std::vector<Contact>& cs) {
      REQUIRE(cs.size() == ref.size());
      for (std::size_t i = 0; i < cs.size(); ++i) {
        Contact a = cs[i], b = ref[i];
        a.triangle = b.triangle = -1;  // names a triangle by its index in the input
        CHECK(a == b);
      }
    };
    std::mt19937 rng(11);
    for (int trial = 0; trial < 5; ++trial) {
      Body s = *body;
      std::shuffle(s.boundary.begin(), s.boundary.end(), rng);
      for (auto& e : s.boundary)
        if (rng() % 2) std::swap(e[0], e[1]);
      std::shuffle(s.triangles.begin(), s.triangles.end(), rng);
      for (auto& t : s.triangles) std::rotate(t.begin(), t.begin() + rng() % 3, t.end());
      Detector fresh;
      same(fresh.detect(s.mesh()));
    }
    for (double f : {0.5, 0.77, 2.0, 5.0}) {
      Params p;
      p.cell_factor = f;
      same(det.detect(body->mesh(), p));
    }
  }
}

TEST_CASE("the hash agrees with the O(n^2) reference on random configurations", "[collision]") {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t compared = 0, inside = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Body m;
    if (trial % 3 != 2) {
      const int na = 3 + rng() % 6, nb = 3 + rng() % 6;
      test::add_grid(m, na, 3 + rng() % 6, 1.0, 0, 0, 0.3 * u(rng), 0.25, rng());
      test::add_grid(m, nb, 3 + rng() % 6, 0.6 + 0.8 * u(rng), (na - 1) * (0.7 + 0.35 * u(rng)), -2 + 4 * u(rng),
                     6.283 * u(rng), 0.25, rng());
    } else {
      m = test::u_strip(0.8 + 0.5 * u(rng), 1.0, 5.0 + 3 * u(rng), 0.4 + 0.2 * u(rng));
      test::press(m, 1.5, 0.3 * u(rng));
      for (int i = 0; i < m.size(); ++i) m.x[i] += 0.05 * (u(rng) - 0.5), m.y[i] += 0.05 * (u(rng) - 0.5);
    }
    Params p;
    p.radius_factor = 0.3 + 0.7 * u(rng);
    p.cell_factor = 0.5 + 1.5 * u(rng);
    INFO("trial " << trial);
    check_against_reference(m, p, &compared);
    Detector det;
    for (const auto& c : det.detect(m.mesh(), p)) inside += c.inside;
  }
  std::printf("random configurations: 150 meshes, %zu contacts (%zu inside) equal to the reference\n", compared,
              inside);
  CHECK(inside > 100);
}

TEST_CASE("threads and a reused triangle incidence give the same contacts", "[collision]") {
  // Two 60 x 60 grids overlapping by about one column: 13,924 triangles, four chunks.
  Body m;
  test::add_grid(m, 60, 60, 1.0, 0, 0);
  test::add_grid(m, 60, 60, 1.0, 58.4, 0.3);
  REQUIRE(m.triangles.size() > 3 * 4096);
  Detector serial;
  const std::vector<Contact> want = serial.detect(m.mesh());
  REQUIRE(want.size() > 60);
  check_against_reference(m, {});
  ThreadPool pool(3);
  Detector threaded;
  threaded.runner = &pool;
  CHECK(threaded.detect(m.mesh()) == want);
  CHECK(threaded.stats().candidate_tests == serial.stats().candidate_tests);
  // The caller's topology version: the incidence of the first call serves the second, after
  // the second grid moved (same topology, other positions), exactly as a fresh detector.
  collision::Mesh versioned = m.mesh();
  versioned.topology_version = 7;
  threaded.detect(versioned);
  for (int i = 0; i < m.size(); ++i)
    if (m.part[static_cast<std::size_t>(i)] == 1) m.x[static_cast<std::size_t>(i)] -= 0.5;
  versioned = m.mesh();
  versioned.topology_version = 7;
  const std::vector<Contact> moved = threaded.detect(versioned);
  Detector fresh;
  CHECK(moved == fresh.detect(m.mesh()));
  CHECK(moved.size() > want.size());
}

TEST_CASE("the kept candidate triangles give a fresh detector's contacts while cells move", "[collision]") {
  // Two 60 x 60 grids pressed together; then many calls with the same topology version while
  // the cells drift by small random steps and, now and then, the second grid slides along the
  // first or is pushed into it: every call must find what a fresh detector finds.
  Body m;
  test::add_grid(m, 60, 60, 1.0, 0, 0);
  test::add_grid(m, 60, 60, 1.0, 58.6, 0.3);
  ThreadPool pool(2);
  Detector kept;
  kept.runner = &pool;
  std::mt19937 rng(17);
  std::normal_distribution<double> step(0, 0.01);
  int reused = 0, rebuilt = 0;
  std::size_t contacts = 0;
  for (int call = 0; call < 40; ++call) {
    if (call > 0) {
      for (int i = 0; i < m.size(); ++i) {
        m.x[static_cast<std::size_t>(i)] += step(rng);
        m.y[static_cast<std::size_t>(i)] += step(rng);
      }
      if (call % 10 == 0)  // a slide along (> half the skin), and at call 30 a push deep into the first grid
        for (int i = 0; i < m.size(); ++i)
          if (m.part[static_cast<std::size_t>(i)] == 1) (call == 30 ? m.x : m.y)[static_cast<std::size_t>(i)] += call == 30 ? -6.0 : 1.1;
    }
    collision::Mesh versioned = m.mesh();
    versioned.topology_version = 3;
    const std::vector<Contact> got = kept.detect(versioned);
    Detector fresh;
    INFO("call " << call);
    REQUIRE(got == fresh.detect(m.mesh()));
    (kept.stats().reused_candidates ? reused : rebuilt)++;
    contacts += got.size();
    // Only a band along the boundary is listed, not the interior.
    CHECK(kept.stats().candidate_triangles < m.triangles.size() / 2);
  }
  CHECK(reused > 20);  // small drifts keep the list
  CHECK(rebuilt >= 4);  // the first call and the jumps rebuild it
  CHECK(contacts > 1000);
}

TEST_CASE("a warm detector does not allocate", "[collision]") {
  Body m = two_squares(3.5, 0.3);
  Detector det;
  det.detect(m.mesh());
  det.detect(m.mesh());
  const long before = g_allocations.load();
  const std::size_t found = det.detect(m.mesh()).size();
  CHECK(g_allocations.load() - before == 0);
  CHECK(found == 8);
}

TEST_CASE("benchmark: detection on ~20,000 triangles", "[collision][bench]") {
  auto time = [](const Body& m, const char* what) {
    Detector det;
    det.detect(m.mesh());
    const int reps = 30;
    std::size_t contacts = 0;
    double best = 1e300, total = 0;  // the minimum is robust to other processes on the machine
    for (int r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      contacts = det.detect(m.mesh()).size();
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      best = std::min(best, ms);
      total += ms;
    }
    std::printf("benchmark %s: %zu triangles, %zu cells, %zu boundary cells, table %zu, %zu tests, %zu contacts: "
                "%.3f ms per detect (min of %d; mean %.3f)\n",
                what, m.triangles.size(), m.x.size(), det.stats().boundary_vertices, det.stats().table_size,
                det.stats().candidate_tests, contacts, best, reps, total / reps);
  };
  Body rest;
  test::add_grid(rest, 101, 101, 1.0, 0, 0, 0, 0.2, 5);
  time(rest, "one square at rest");
  Body pair;
  test::add_grid(pair, 71, 71, 1.0, 0, 0, 0, 0.2, 5);
  test::add_grid(pair, 71, 71, 1.0, 69.5, 3.3, 0.05, 0.2, 6);
  time(pair, "two overlapping squares");
  Body strip = test::u_strip(2.0, 3.0, 600.0, 0.25);
  test::press(strip, 10.0, 0.0016);
  time(strip, "a long pressed U strip");
}
