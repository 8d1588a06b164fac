// Boundary surfaces of tetrahedral organisms: extraction, Loop subdivision, and the checks a
// viewer relies on (watertight, consistently oriented, Euler characteristic, volume).
#include "surface/surface.h"
#include "tet_meshes.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <map>

extern std::atomic<long> g_allocations;

namespace {

using namespace sds;
using test::TetBody;

surface::TetMesh mesh_of(const TetBody& b, std::span<const double> scalar = {}, bool radius = true) {
  return {b.x, b.y, b.z, b.tets, radius ? std::span<const double>(b.radius) : std::span<const double>(), scalar};
}

void check_closed(const surface::Surface& s, long euler) {
  const surface::Topology t = surface::topology(s);
  INFO("V " << t.vertices << " E " << t.edges << " F " << t.faces << " open " << t.open_edges << " non-manifold "
            << t.nonmanifold_edges << " misoriented " << t.misoriented_edges);
  CHECK(t.watertight());
  CHECK(t.oriented());
  CHECK(t.euler == euler);
  CHECK(t.volume > 0);
  CHECK(2 * t.edges == 3 * t.faces);
}

// The largest angle between the normals of two faces that share an edge, in degrees.
double sharpest_bend_degrees(const surface::Surface& s) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::array<double, 3>>> normals;
  for (const auto& t : s.triangles) {
    const double ax = s.x[t[1]] - s.x[t[0]], ay = s.y[t[1]] - s.y[t[0]], az = s.z[t[1]] - s.z[t[0]];
    const double bx = s.x[t[2]] - s.x[t[0]], by = s.y[t[2]] - s.y[t[0]], bz = s.z[t[2]] - s.z[t[0]];
    std::array<double, 3> n{ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx};
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& c : n) c /= l;
    for (int k = 0; k < 3; ++k) normals[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}].push_back(n);
  }
  double worst = 0;
  for (const auto& [edge, n] : normals) {
    const double c = n[0][0] * n[1][0] + n[0][1] * n[1][1] + n[0][2] * n[1][2];
    worst = std::max(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180 / 3.14159265358979323846);
  }
  return worst;
}

}  // namespace

TEST_CASE("the boundary of a ball: closed, outward, Euler 2, enclosing the tetrahedra's volume", "[surface]") {
  const TetBody ball = test::ball_body(5, 2.0);
  surface::SurfaceBuilder builder;
  surface::Options o;
  o.levels = 0, o.inflate = 0;
  REQUIRE(builder.build(mesh_of(ball), o));
  const surface::Surface& s = builder.surface();
  check_closed(s, 2);
  // A 5×5×5 box has 6·25 squares = 300 boundary triangles on 6·25 − 12·4 + 8... cells: 6n²+2.
  CHECK(s.triangles.size() == 300);
  CHECK(s.vertex_count() == 6 * 25 + 2);
  CHECK(surface::topology(s).volume == Approx(test::total_volume(ball)).epsilon(1e-12));
  // Control vertices are the boundary cells, ascending, at their positions.
  for (std::size_t i = 0; i < s.vertex_count(); ++i) {
    const std::int32_t c = builder.control_cells()[i];
    CHECK(s.x[i] == ball.x[c]);
    if (i > 0) CHECK(c > builder.control_cells()[i - 1]);
  }
}

TEST_CASE("Loop subdivision keeps the surface closed and oriented and smooths it", "[surface]") {
  const TetBody ball = test::ball_body(4, 2.0);
  surface::SurfaceBuilder builder;
  surface::Options o;
  o.inflate = 0;
  o.levels = 0;
  REQUIRE(builder.build(mesh_of(ball), o));
  const surface::Topology t0 = surface::topology(builder.surface());
  for (int levels : {1, 2, 3}) {
    o.levels = levels;
    REQUIRE(builder.build(mesh_of(ball), o));
    const surface::Surface& s = builder.surface();
    check_closed(s, 2);
    CHECK(s.triangles.size() == t0.faces << (2 * levels));
    // Loop is approximating: the volume shrinks a little, never collapses.
    const double v = surface::topology(s).volume;
    CHECK(v < t0.volume);
    CHECK(v > 0.8 * t0.volume);
  }
  // Smoother: the sharpest bend between neighbouring faces (90° on a cube's edges) falls with
  // every level (Loop's limit surface is C¹: the bend goes to zero).
  const TetBody cube = test::box_body(4, 4, 4, 1.0);
  double previous = 91;
  for (int levels : {0, 1, 2, 3}) {
    o.levels = levels;
    REQUIRE(builder.build(mesh_of(cube), o));
    const double bend = sharpest_bend_degrees(builder.surface());
    INFO("levels " << levels << ": sharpest bend " << bend << " degrees");
    CHECK(bend < previous * (levels == 0 ? 1.0 : 0.75));
    previous = bend;
  }
  CHECK(previous < 25);
}

TEST_CASE("the scalar follows the same subdivision weights as the positions", "[surface]") {
  const TetBody ball = test::ball_body(4, 2.0);
  std::vector<double> scalar(ball.x);  // the scalar is the x coordinate
  surface::SurfaceBuilder builder;
  surface::Options o;
  o.inflate = 0;
  REQUIRE(builder.build(mesh_of(ball, scalar), o));
  const surface::Surface& s = builder.surface();
  REQUIRE(s.scalar.size() == s.vertex_count());
  for (std::size_t i = 0; i < s.vertex_count(); ++i) REQUIRE(s.scalar[i] == Approx(s.x[i]).margin(1e-12));
  std::vector<double> constant(ball.size(), 0.25);
  REQUIRE(builder.build(mesh_of(ball, constant), o));
  for (double v : builder.surface().scalar) REQUIRE(v == Approx(0.25).margin(1e-14));
}

TEST_CASE("inflation pushes the surface out by the cells' radii", "[surface]") {
  const TetBody ball = test::ball_body(4, 2.0);
  surface::SurfaceBuilder builder;
  surface::Options o;
  o.levels = 0, o.inflate = 0;
  REQUIRE(builder.build(mesh_of(ball), o));
  const double v0 = surface::topology(builder.surface()).volume;
  o.inflate = 1;  // radius 0.5: the ball's radius grows from ~2 to ~2.5
  REQUIRE(builder.build(mesh_of(ball), o));
  const double v1 = surface::topology(builder.surface()).volume;
  CHECK(v1 / v0 == Approx(std::pow(2.5 / 2.0, 3)).epsilon(0.1));
}

TEST_CASE("two lobes, a torus: the surface's topology is the organism's", "[surface]") {
  surface::SurfaceBuilder builder;
  const TetBody u = test::u_body(test::UShape{}, 1.0);
  REQUIRE(builder.build(mesh_of(u)));
  check_closed(builder.surface(), 2);
  // A ring of cubes around a hole: genus 1.
  const TetBody ring = test::voxel_body(4, 4, 2, 1.0, [](int i, int j, int) { return !(i >= 1 && i <= 2 && j >= 1 && j <= 2); });
  REQUIRE(builder.build(mesh_of(ring)));
  check_closed(builder.surface(), 0);
  // Two separate balls: two spheres.
  TetBody two = test::box_body(2, 2, 2, 1.0);
  const TetBody other = test::box_body(2, 2, 2, 1.0);
  const std::int32_t base = static_cast<std::int32_t>(two.size());
  for (std::size_t v = 0; v < other.size(); ++v) {
    two.x.push_back(other.x[v] + 5), two.y.push_back(other.y[v]), two.z.push_back(other.z[v]);
    two.radius.push_back(other.radius[v]);
  }
  for (auto t : other.tets) two.tets.push_back({t[0] + base, t[1] + base, t[2] + base, t[3] + base});
  REQUIRE(builder.build(mesh_of(two)));
  check_closed(builder.surface(), 4);
}

TEST_CASE("two parts touching along an edge: the non-manifold edge is a crease and stays closed", "[surface]") {
  // Cubes (0,0,0) and (1,1,0) of a 2×2×1 grid share only the edge x = y = 1.
  const TetBody b = test::voxel_body(2, 2, 1, 1.0, [](int i, int j, int) { return i == j; });
  surface::SurfaceBuilder builder;
  surface::Options o;
  o.levels = 0, o.inflate = 0;
  REQUIRE(builder.build(mesh_of(b), o));
  const surface::Topology t0 = surface::topology(builder.surface());
  CHECK(t0.nonmanifold_edges == 1);
  CHECK(t0.open_edges == 0);
  o.levels = 2;
  REQUIRE(builder.build(mesh_of(b), o));
  const surface::Topology t2 = surface::topology(builder.surface());
  CHECK(t2.nonmanifold_edges == 4);  // the crease edge split twice
  CHECK(t2.open_edges == 0);
  CHECK(t2.misoriented_edges == 0);
  CHECK(t2.volume > 0);
}

TEST_CASE("invalid tetrahedral meshes are refused with a message", "[surface]") {
  surface::SurfaceBuilder builder;
  TetBody b = test::box_body(1, 1, 1, 1.0);
  TetBody bad = b;
  bad.tets.push_back(bad.tets[0]);
  bad.tets.push_back(bad.tets[0]);  // one face now in three tetrahedra
  CHECK_FALSE(builder.build(mesh_of(bad)));
  CHECK_THAT(builder.error(), Catch::Contains("belongs to 3 tetrahedra"));
  bad = b;
  bad.tets[2][1] = 99;
  CHECK_FALSE(builder.build(mesh_of(bad)));
  CHECK_THAT(builder.error(), Catch::Contains("tetrahedron 2 refers to cell 99 of 8"));
  bad = b;
  bad.tets[1][3] = bad.tets[1][0];
  CHECK_FALSE(builder.build(mesh_of(bad)));
  CHECK_THAT(builder.error(), Catch::Contains("tetrahedron 1 repeats a cell"));
  std::vector<double> short_scalar(3, 0.0);
  CHECK_FALSE(builder.build(mesh_of(b, short_scalar)));
  CHECK_THAT(builder.error(), Catch::Contains("one value per cell (8 cells)"));
}

TEST_CASE("a warm surface builder does not allocate", "[surface]") {
  const TetBody ball = test::ball_body(4, 2.0);
  std::vector<double> scalar(ball.z);
  surface::SurfaceBuilder builder;
  REQUIRE(builder.build(mesh_of(ball, scalar)));
  REQUIRE(builder.build(mesh_of(ball, scalar)));
  const long before = g_allocations.load();
  REQUIRE(builder.build(mesh_of(ball, scalar)));
  CHECK(g_allocations.load() - before == 0);
}
