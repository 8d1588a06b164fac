// 3D collisions: the spatial-hash detector against an O(n²) reference, Heidelberger depths on
// configurations with known answers, momentum conservation, determinism, no allocation when
// warm, and a two-lobe organism pressed together that does not interpenetrate.
#include "collision/collision3d.h"
#include "physics/physics.h"
#include "tet_meshes.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <limits>
#include <numeric>
#include <set>

extern std::atomic<long> g_allocations;

namespace {

using namespace sds;
using collision::Adjacency;
using test::TetBody;

collision::Mesh3 mesh_of(const TetBody& b) { return {b.x, b.y, b.z, b.tets}; }

// Appends b to a, rotated by `angle` about z and then shifted.
void append(TetBody& a, const TetBody& b, double dx, double dy, double dz, double angle = 0) {
  const std::int32_t base = static_cast<std::int32_t>(a.size());
  const double c = std::cos(angle), s = std::sin(angle);
  for (std::size_t v = 0; v < b.size(); ++v) {
    a.x.push_back(c * b.x[v] - s * b.y[v] + dx);
    a.y.push_back(s * b.x[v] + c * b.y[v] + dy);
    a.z.push_back(b.z[v] + dz);
    a.radius.push_back(b.radius[v]);
  }
  for (auto t : b.tets) {
    for (auto& v : t) v += base;
    a.tets.push_back(t);
  }
  test::build_edges(a);
}

// O(n²): for each cell, of the non-adjacent tetrahedra that contain it the first by sorted corners.
std::vector<std::int32_t> reference(const TetBody& b, Adjacency adjacency) {
  std::vector<std::set<std::int32_t>> ring(b.size());
  for (const auto& e : b.edges) ring[e[0]].insert(e[1]), ring[e[1]].insert(e[0]);
  std::vector<std::int32_t> out(b.size(), -1);
  for (std::size_t v = 0; v < b.size(); ++v)
    for (std::size_t t = 0; t < b.tets.size(); ++t) {
      const auto& c = b.tets[t];
      bool adjacent = false;
      for (std::int32_t u : c)
        adjacent = adjacent || u == static_cast<std::int32_t>(v) || (adjacency == Adjacency::one_ring && ring[v].count(u));
      if (adjacent) continue;
      std::array<double, 4> w;
      const std::array<std::array<double, 3>, 4> p{{{b.x[c[0]], b.y[c[0]], b.z[c[0]]},
                                                    {b.x[c[1]], b.y[c[1]], b.z[c[1]]},
                                                    {b.x[c[2]], b.y[c[2]], b.z[c[2]]},
                                                    {b.x[c[3]], b.y[c[3]], b.z[c[3]]}}};
      auto sorted = [](std::array<std::int32_t, 4> c) {
        std::sort(c.begin(), c.end());
        return c;
      };
      if (collision::in_tetrahedron({b.x[v], b.y[v], b.z[v]}, p, w) &&
          (out[v] < 0 || sorted(c) < sorted(b.tets[out[v]])))
        out[v] = static_cast<std::int32_t>(t);
    }
  return out;
}

std::size_t count_penetrating(const std::vector<std::int32_t>& inside) {
  return static_cast<std::size_t>(std::count_if(inside.begin(), inside.end(), [](std::int32_t t) { return t >= 0; }));
}

// Two jittered boxes overlapping at an angle, and a crumpled box (every cell displaced by up
// to 0.6 edge: inverted and overlapping tetrahedra inside one part).
TetBody random_mesh(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  if (seed % 3 == 2) {
    TetBody b = test::box_body(5, 4, 4, 1.0);
    std::uniform_real_distribution<double> d(-0.6, 0.6);
    for (std::size_t v = 0; v < b.size(); ++v) b.x[v] += d(rng), b.y[v] += d(rng), b.z[v] += d(rng);
    return b;
  }
  TetBody a = test::box_body(5, 5, 4, 1.0, 0.25, seed);
  const TetBody b = test::box_body(3 + seed % 3, 4, 3, 0.8 + 0.3 * u(rng), 0.25, seed + 100);
  append(a, b, 2 + 2 * u(rng), 1 + 2 * u(rng), 1 + 2 * u(rng), 3 * u(rng));
  return a;
}

}  // namespace

TEST_CASE("in_tetrahedron: inside with barycentric weights, outside, either orientation, degenerate",
          "[collision3d]") {
  const std::array<std::array<double, 3>, 4> t{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  std::array<double, 4> w;
  REQUIRE(collision::in_tetrahedron({0.1, 0.2, 0.3}, t, w));
  CHECK(w[0] == Approx(0.4));
  CHECK(w[1] == Approx(0.1));
  CHECK(w[2] == Approx(0.2));
  CHECK(w[3] == Approx(0.3));
  CHECK_FALSE(collision::in_tetrahedron({0.5, 0.5, 0.5}, t, w));
  CHECK_FALSE(collision::in_tetrahedron({-0.01, 0.2, 0.2}, t, w));
  const std::array<std::array<double, 3>, 4> flipped{t[0], t[2], t[1], t[3]};
  REQUIRE(collision::in_tetrahedron({0.1, 0.2, 0.3}, flipped, w));
  CHECK(w[2] == Approx(0.1));
  const std::array<std::array<double, 3>, 4> flat{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}};
  CHECK_FALSE(collision::in_tetrahedron({0.2, 0.2, 0}, flat, w));
}

TEST_CASE("3D detection matches the O(n^2) reference on random meshes", "[collision3d]") {
  std::size_t total = 0;
  for (unsigned seed = 1; seed <= 9; ++seed) {
    const TetBody b = random_mesh(seed);
    for (Adjacency adjacency : {Adjacency::one_ring, Adjacency::incident}) {
      collision::Params3 params;
      params.adjacency = adjacency;
      const auto expected = reference(b, adjacency);
      for (double cell_factor : {0.5, 1.0, 2.5})
        for (double dense_grid_limit : {8.0, 0.0}) {  // the dense grid and the hash table
          params.cell_factor = cell_factor;
          params.dense_grid_limit = dense_grid_limit;
          collision::Detector3 detector;
          const auto& got = detector.find_penetrations(mesh_of(b), params);
          INFO("seed " << seed << " cell factor " << cell_factor << " adjacency " << int(adjacency) << " dense "
                       << dense_grid_limit);
          CHECK(detector.stats().dense == (dense_grid_limit > 0));
          REQUIRE(got == expected);
          CHECK(detector.stats().penetrating == count_penetrating(expected));
        }
      total += count_penetrating(expected);
    }
  }
  CHECK(total > 100);  // the meshes do overlap: the comparison is not between empty sets
}

TEST_CASE("3D detection of the boundary cells only matches the reference restricted to them", "[collision3d]") {
  std::size_t total = 0;
  for (unsigned seed : {1u, 3u, 4u, 7u}) {
    const TetBody b = random_mesh(seed);
    std::vector<surface::BoundaryFace> faces;
    surface::SortScratch<4> scratch;
    std::string error;
    REQUIRE(surface::boundary_faces(b.tets, faces, scratch, error));
    std::vector<std::uint8_t> boundary(b.size(), 0);
    for (const auto& f : faces)
      for (std::int32_t c : f.corners) boundary[c] = 1;
    auto expected = reference(b, Adjacency::one_ring);
    const std::size_t all = count_penetrating(expected);
    for (std::size_t v = 0; v < b.size(); ++v)
      if (!boundary[v]) expected[v] = -1;
    collision::Mesh3 mesh = mesh_of(b);
    mesh.tested = boundary;
    for (double dense : {8.0, 0.0}) {
      collision::Params3 params;
      params.dense_grid_limit = dense;
      collision::Detector3 detector;
      INFO("seed " << seed << " dense " << dense);
      REQUIRE(detector.find_penetrations(mesh, params) == expected);
    }
    total += count_penetrating(expected);
    CHECK(count_penetrating(expected) <= all);
  }
  CHECK(total > 20);
}

TEST_CASE("a sprawling organism is hashed, and the contacts are the same as on a dense grid", "[collision3d]") {
  TetBody b = random_mesh(1);
  append(b, test::box_body(2, 2, 2, 1.0), 1e5, 0, 0);  // a far part: the bounding box holds ~10^14 grid cells
  const auto expected = reference(b, Adjacency::one_ring);
  collision::Detector3 detector;
  const auto contacts = detector.detect(mesh_of(b));
  CHECK_FALSE(detector.stats().dense);
  CHECK(detector.penetrated() == expected);
  TetBody near = b;  // the same organism with the far part brought close (but not touching)
  for (std::size_t v = b.size() - 27; v < b.size(); ++v) near.x[v] -= 1e5 - 40;
  const auto near_contacts = detector.detect(mesh_of(near));
  CHECK(detector.stats().dense);
  REQUIRE(near_contacts.size() == contacts.size());
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    CHECK(near_contacts[i].vertex == contacts[i].vertex);
    CHECK(near_contacts[i].nx == Approx(contacts[i].nx).margin(1e-9));
  }
}

TEST_CASE("a cell that is not a number or exploded far away hides no other contact", "[collision3d]") {
  const TetBody clean = random_mesh(1);
  const auto expected = reference(clean, Adjacency::one_ring);
  // Two cells of tetrahedra that penetrate nothing: find them by the reference on the clean mesh.
  std::vector<char> touched(clean.size(), 0);
  for (std::size_t v = 0; v < clean.size(); ++v)
    if (expected[v] >= 0) {
      touched[v] = 1;
      for (std::int32_t c : clean.tets[expected[v]]) touched[c] = 1;
    }
  std::vector<std::int32_t> quiet;
  for (std::size_t v = 0; v < clean.size() && quiet.size() < 2; ++v)
    if (!touched[v]) quiet.push_back(static_cast<std::int32_t>(v));
  REQUIRE(quiet.size() == 2);
  std::array<double, 4> w;
  CHECK_FALSE(collision::in_tetrahedron({std::nan(""), 0.1, 0.1}, {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, w));
  for (double bad : {std::nan(""), 1e300, std::numeric_limits<double>::infinity()}) {
    TetBody b = clean;
    b.x[quiet[0]] = bad;
    b.z[quiet[1]] = -bad;
    collision::Detector3 detector;
    detector.detect(mesh_of(b));
    INFO("bad coordinate " << bad);
    for (std::size_t v = 0; v < b.size(); ++v)
      if (expected[v] >= 0) CHECK(detector.penetrated()[v] >= 0);
    CHECK(detector.contacts().size() == count_penetrating(expected));
    for (const auto& c : detector.contacts()) CHECK(std::isfinite(c.depth));
  }
}

TEST_CASE("3D contacts do not depend on the order of the tetrahedra or their corners", "[collision3d]") {
  const TetBody b = random_mesh(4);
  TetBody shuffled = b;
  std::mt19937 rng(7);
  std::shuffle(shuffled.tets.begin(), shuffled.tets.end(), rng);
  for (auto& t : shuffled.tets) std::rotate(t.begin(), t.begin() + rng() % 4, t.end());
  collision::Detector3 d1, d2;
  const auto c1 = d1.detect(mesh_of(b));
  const auto c2 = d2.detect(mesh_of(shuffled));
  REQUIRE(c1.size() == c2.size());
  REQUIRE(c1.size() > 10);
  for (std::size_t i = 0; i < c1.size(); ++i) {
    INFO("contact " << i << " vertex " << c1[i].vertex << " hops " << c1[i].hops << "/" << c2[i].hops << " n " << c1[i].nx << "," << c1[i].ny << "," << c1[i].nz << " vs " << c2[i].nx << "," << c2[i].ny << "," << c2[i].nz);
    CHECK(c1[i].vertex == c2[i].vertex);
    CHECK(c1[i].depth == Approx(c2[i].depth).margin(1e-12));
    CHECK(c1[i].nx == Approx(c2[i].nx).margin(1e-12));
    CHECK(c1[i].hops == c2[i].hops);
  }
  collision::Detector3 d3;  // and a second run is identical
  CHECK(d3.detect(mesh_of(b)) == c1);
}

TEST_CASE("Heidelberger depths: a box pushed into another is pushed back along the face normal by the depth",
          "[collision3d]") {
  // A: cubes [0,6]³. B: [4.5,7.5] × [1.5,4.5]²: its layers x = 4.5 and 5.5 are inside A, 1.5
  // and 0.5 below A's face x = 6. Layer 5.5 has edges to cells outside (border, hops 0);
  // layer 4.5 only to layer 5.5 (propagated, hops 1).
  TetBody body = test::box_body(6, 6, 6, 1.0);
  append(body, test::box_body(3, 3, 3, 1.0), 4.5, 1.5, 1.5);
  const std::size_t a_cells = 7 * 7 * 7;
  collision::Detector3 detector;
  const auto& contacts = detector.detect(mesh_of(body));
  std::size_t b_contacts = 0, hops1 = 0;
  for (const auto& c : contacts) {
    if (static_cast<std::size_t>(c.vertex) < a_cells) continue;
    ++b_contacts;
    const double x = body.x[c.vertex];
    INFO("cell " << c.vertex << " at x = " << x);
    CHECK(c.nx == Approx(1).margin(1e-9));
    const double margin = collision::Params3{}.margin * detector.stats().cell_size;
    CHECK(c.depth == Approx(6 - x + margin).margin(1e-9));
    CHECK(c.hops == (x < 5 ? 1 : 0));
    hops1 += c.hops == 1;
  }
  CHECK(b_contacts == 2 * 16);
  CHECK(hops1 == 16);
}

TEST_CASE("a boundary triangle too big for the grid still stops the edges that cross it", "[collision3d]") {
  // A: one cube [0,60]³ of six tetrahedra, so its face x = 60 is two triangles covering
  // thousands of grid cells (the grid follows B's unit edges); B: unit cubes [58.5,70.5] ×
  // [20,32]², layers x = 58.5 and 59.5 inside A. Everything is then turned (about z, then x)
  // so the big faces' bounding boxes are not flat. B's short edges must find A's face by
  // their crossings (hops 0 and 1), not fall back to the closest triangle.
  TetBody body = test::box_body(1, 1, 1, 60.0);
  const std::size_t a_cells = body.size();
  append(body, test::box_body(12, 12, 12, 1.0), 58.5, 20, 20);
  const double cz = std::cos(0.6), sz = std::sin(0.6), cx = std::cos(0.4), sx = std::sin(0.4);
  auto turn = [&](double& x, double& y, double& z) {
    const double x1 = cz * x - sz * y, y1 = sz * x + cz * y;
    const double y2 = cx * y1 - sx * z, z2 = sx * y1 + cx * z;
    x = x1, y = y2, z = z2;
  };
  std::vector<double> local_x = body.x;
  for (std::size_t v = 0; v < body.size(); ++v) turn(body.x[v], body.y[v], body.z[v]);
  double nx = 1, ny = 0, nz = 0;  // A's face normal, turned the same way
  turn(nx, ny, nz);
  collision::Detector3 detector;
  const auto& contacts = detector.detect(mesh_of(body));
  const double margin = collision::Params3{}.margin * detector.stats().cell_size;
  REQUIRE(detector.stats().cell_size < 5);  // A's faces really are far bigger than a grid cell
  std::size_t b_contacts = 0;
  for (const auto& c : contacts) {
    if (static_cast<std::size_t>(c.vertex) < a_cells) continue;
    ++b_contacts;
    const double x = local_x[c.vertex];
    INFO("cell " << c.vertex << " at local x = " << x);
    CHECK(c.hops == (x < 59 ? 1 : 0));
    CHECK(c.nx == Approx(nx).margin(1e-9));
    CHECK(c.ny == Approx(ny).margin(1e-9));
    CHECK(c.nz == Approx(nz).margin(1e-9));
    CHECK(c.depth == Approx(60 - x + margin).margin(1e-9));
  }
  CHECK(b_contacts == 2 * 13 * 13);
  CHECK(detector.stats().closest_triangle_fallbacks == 0);
}

TEST_CASE("a part entirely inside another is sent to the closest boundary triangle", "[collision3d]") {
  TetBody body = test::box_body(6, 6, 6, 1.0);
  append(body, test::box_body(1, 1, 1, 0.5), 2.2, 2.3, 2.9);
  collision::Detector3 detector;
  const auto& contacts = detector.detect(mesh_of(body));
  std::size_t inner = 0;
  for (const auto& c : contacts) {
    if (c.vertex < 343) continue;
    ++inner;
    CHECK(c.hops == -1);
    CHECK(c.depth > 0);
    CHECK(std::hypot(c.nx, c.ny, c.nz) == Approx(1));
  }
  CHECK(inner == 8);
  CHECK(detector.stats().closest_triangle_fallbacks >= 8);
}

TEST_CASE("the 3D response conserves momentum and resolves overlaps", "[collision3d]") {
  TetBody b = random_mesh(1);
  const std::size_t n = b.size();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.5, 2);
  std::vector<double> mass(n), vx(n), vy(n), vz(n);
  for (std::size_t i = 0; i < n; ++i) mass[i] = u(rng), vx[i] = u(rng) - 1, vy[i] = u(rng) - 1, vz[i] = u(rng) - 1;
  auto moments = [&] {
    std::array<double, 6> m{};
    for (std::size_t i = 0; i < n; ++i) {
      m[0] += mass[i] * b.x[i], m[1] += mass[i] * b.y[i], m[2] += mass[i] * b.z[i];
      m[3] += mass[i] * vx[i], m[4] += mass[i] * vy[i], m[5] += mass[i] * vz[i];
    }
    return m;
  };
  const auto before = moments();
  REQUIRE(count_penetrating(reference(b, Adjacency::one_ring)) > 10);
  collision::Detector3 detector;
  const int iterations = collision::resolve(detector, mesh_of(b), {b.x, b.y, b.z}, {vx, vy, vz}, mass, {}, {}, 30);
  CHECK(iterations >= 1);
  const auto after = moments();
  for (int k = 0; k < 6; ++k) CHECK(after[k] == Approx(before[k]).margin(1e-9));
  CHECK(count_penetrating(reference(b, Adjacency::one_ring)) == 0);
}

TEST_CASE("a warm 3D detector does not allocate", "[collision3d]") {
  const TetBody b = random_mesh(4);
  collision::Detector3 detector;
  detector.detect(mesh_of(b));
  detector.detect(mesh_of(b));
  REQUIRE_FALSE(detector.contacts().empty());
  const long before = g_allocations.load();
  detector.detect(mesh_of(b));
  CHECK(g_allocations.load() - before == 0);
}

namespace {

// The U's arm tops, pushed towards each other by active forces for `steps` steps of physics
// (and the collision response, at most `iterations` rounds, when `collide`); returns the
// most penetrating cells seen at the end of any step. With `boundary_only` the detector tests
// only the boundary cells and their neighbours against the tetrahedra, as the 3D step does
// (Mesh3::tested); the count is still over every cell. (Boundary cells alone let 3 cells of
// the first interior layer into the other arm at force 1.5.)
std::size_t press_u(bool collide, int steps, double force, int iterations, TetBody& b, bool boundary_only = false) {
  const test::UShape shape;
  b = test::u_body(shape, 1.0);
  const std::size_t n = b.size();
  std::vector<double> vx(n, 0), vy(n, 0), vz(n, 0), mass(n, 1), fx(n, 0), fy(n, 0), fz(n, 0);
  const double top = shape.height() - 2;
  for (std::size_t v = 0; v < n; ++v)
    if (b.z[v] >= top) fx[v] = b.x[v] < shape.width() / 2.0 ? force : -force;
  physics::Physics<3> physics;
  const physics::Bodies<3> bodies{{b.x, b.y, b.z}, {vx, vy, vz}, mass, b.radius, {fx, fy, fz}};
  const physics::Connectivity<3> connectivity{b.edges, b.tets, {}, {}, {}, {}};
  physics::Params params;
  params.kd = 2, params.kv = 2, params.damping = 1;
  collision::Detector3 detector;
  std::vector<std::uint8_t> boundary;
  if (boundary_only) {
    std::vector<surface::BoundaryFace> faces;
    surface::SortScratch<4> scratch;
    std::string error;
    REQUIRE(surface::boundary_faces(b.tets, faces, scratch, error));
    boundary.assign(n, 0);
    for (const auto& f : faces)
      for (std::int32_t c : f.corners) boundary[static_cast<std::size_t>(c)] = 1;
    std::vector<std::uint8_t> ring = boundary;  // and their neighbours, as the step tests
    for (const auto& e : b.edges)
      if (boundary[static_cast<std::size_t>(e[0])] || boundary[static_cast<std::size_t>(e[1])])
        ring[static_cast<std::size_t>(e[0])] = ring[static_cast<std::size_t>(e[1])] = 1;
    boundary = ring;
  }
  std::size_t worst = 0;
  for (int s = 0; s < steps; ++s) {
    physics.step(bodies, connectivity, params, 0.1);
    collision::Mesh3 mesh = mesh_of(b);
    mesh.tested = boundary;
    if (collide) collision::resolve(detector, mesh, {b.x, b.y, b.z}, {vx, vy, vz}, mass, {}, {}, iterations);
    worst = std::max(worst, count_penetrating(reference(b, Adjacency::one_ring)));
  }
  return worst;
}

}  // namespace

TEST_CASE("a two-lobe organism pressed together does not interpenetrate", "[collision3d]") {
  TetBody free_body, colliding;
  const std::size_t without = press_u(false, 40, 0.8, 0, free_body);
  const std::size_t with = press_u(true, 40, 0.8, 8, colliding);  // resolve()'s default rounds
  INFO("penetrating cells without collisions: " << without);
  CHECK(without > 10);  // the arms are pressed hard enough to pass into each other ...
  CHECK(with == 0);     // ... and the response keeps every cell out of the other arm
  // The arms did move towards each other (the gap closed), they were not just held apart.
  const test::UShape shape;
  const TetBody rest = test::u_body(shape, 1.0);
  double gap = 1e9;
  for (std::size_t a = 0; a < rest.size(); ++a)
    for (std::size_t b = 0; b < rest.size(); ++b)
      if (rest.z[a] > shape.base && rest.z[b] > shape.base && rest.x[a] <= shape.thick &&
          rest.x[b] >= shape.thick + shape.gap)
        gap = std::min(gap, std::hypot(colliding.x[b] - colliding.x[a], colliding.y[b] - colliding.y[a],
                                       colliding.z[b] - colliding.z[a]));
  INFO("closest cells of the two arms: " << gap << " (1 at rest)");
  CHECK(gap < 0.5);
}

TEST_CASE("arms forced past each other are still kept apart (more response rounds)", "[collision3d]") {
  // Twice the force: the arm tops slide along each other and cells of the arms' far sides get
  // pushed in; the Gauss–Seidel response then needs up to ~16 rounds in a step.
  TetBody free_body, colliding;
  CHECK(press_u(false, 40, 1.5, 0, free_body) > 20);
  CHECK(press_u(true, 40, 1.5, 32, colliding) == 0);
}

TEST_CASE("testing only the cells at and next to the boundary, as the 3D step does, keeps the arms apart",
          "[collision3d]") {
  // No cell at all (interior ones included) ends a step inside the other arm, at both forces.
  TetBody colliding;
  CHECK(press_u(true, 40, 0.8, 8, colliding, true) == 0);
  CHECK(press_u(true, 40, 1.5, 32, colliding, true) == 0);
}
