// 3D embryos: about the requested cell count, valid, well shaped, with a closed boundary; the
// OBJ reader's errors name the file and line.
#include "helpers.h"

#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>

using namespace sds;
using namespace sds::test3d;

namespace {

// The boundary is a closed, consistently oriented surface: each boundary edge on exactly two
// boundary faces, once each way. Returns its Euler characteristic.
long closed_boundary_euler(const Complex& k) {
  auto faces = boundary_faces(k);
  std::map<std::pair<CellIndex, CellIndex>, int> directed;
  std::set<CellIndex> verts;
  for (const auto& f : faces)
    for (int j = 0; j < 3; ++j) {
      ++directed[{f[j], f[(j + 1) % 3]}];
      verts.insert(f[j]);
    }
  for (const auto& [e, n] : directed) {
    INFO("boundary edge " << e.first << "-" << e.second);
    REQUIRE(n == 1);
    REQUIRE(directed.count({e.second, e.first}) == 1);
  }
  return long(verts.size()) - long(directed.size() / 2) + long(faces.size());
}

void check_embryo(const Complex& k, int requested, double min_dihedral_deg) {
  REQUIRE_VALID(k);
  INFO("cells " << k.cell_count() << " requested " << requested);
  CHECK(std::abs(double(k.cell_count()) - requested) <= 0.15 * requested);
  CHECK(closed_boundary_euler(k) == 2);
  topo3d::QualityStats q = topo3d::measure_quality(k);
  INFO("min dihedral " << q.min_dihedral_deg << " max valence " << q.max_valence);
  CHECK(q.min_dihedral_deg >= min_dihedral_deg);
  for (CellIndex c : k.cells()) REQUIRE(k.radius(c) > 0);
}

std::string write_file(const std::string& name, const std::string& text) {
  std::string path = std::string(SDS_RUNTIME3D_TEST_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kOctahedron =
    "# an octahedron\nv 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
    "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";

}  // namespace

TEST_CASE("sphere, ellipsoid and box embryos", "[runtime3d][embryo]") {
  for (int cells : {60, 500, 3000}) {
    INFO("sphere of " << cells);
    Complex k = mesh3d::sphere(2.0, cells);
    check_embryo(k, cells, 8.0);
    // The cells fill the ball: none outside, and its volume is mostly covered.
    double volume = 0;
    for (SimplexIndex s : k.simplices()) volume += k.signed_volume(s);
    CHECK(volume == Approx(4.0 / 3.0 * M_PI * 8).epsilon(cells < 100 ? 0.3 : 0.1));  // a polyhedral ball
  }
  check_embryo(mesh3d::ellipsoid(3.0, 1.0, 1.5, 800), 800, 8.0);
  check_embryo(mesh3d::box(2.0, 1.0, 3.0, 600), 600, 8.0);
  CHECK_THROWS_AS(mesh3d::sphere(-1, 100), std::invalid_argument);
  CHECK_THROWS_AS(mesh3d::box(1, 1, 1, 2), std::invalid_argument);
}

TEST_CASE("built-in embryos are as fine on the surface as inside", "[runtime3d][embryo]") {
  // The surface is kept as built at the cell spacing: surface cells are neither more crowded
  // nor lighter than interior ones (when TetGen refined it, a 3000-cell sphere was 65% surface
  // cells of 0.63 times the interior radius, smallest 0.034 against 0.16 inside).
  struct Case {
    Complex k;
    double max_surface_share;
  };
  Case cases[] = {{mesh3d::sphere(2.0, 3000), 0.40}, {mesh3d::sphere(5.0, 20000), 0.25},
                  {mesh3d::ellipsoid(3.0, 1.0, 1.5, 2000), 0.55}, {mesh3d::box(2.0, 1.0, 3.0, 2000), 0.55}};
  for (const Case& c : cases) {
    const Complex& k = c.k;
    const mesh3d::CellSizes z = mesh3d::cell_sizes(k);
    REQUIRE(z.interior > 0);
    INFO(k.cell_count() << " cells, " << z.surface << " on the surface; radius " << z.surface_radius << " on it, "
                        << z.interior_radius << " inside, smallest " << z.smallest_radius);
    CHECK(double(z.surface) / double(k.cell_count()) <= c.max_surface_share);
    CHECK(z.surface_radius >= 0.85 * z.interior_radius);
    CHECK(z.smallest_radius >= 0.6 * z.interior_radius);
  }
}

TEST_CASE("embryos are deterministic", "[runtime3d][embryo]") {
  Complex a = mesh3d::sphere(1.0, 400), b = mesh3d::sphere(1.0, 400);
  REQUIRE(a.cell_count() == b.cell_count());
  REQUIRE(a.simplex_count() == b.simplex_count());
  for (SimplexIndex s : a.simplices()) REQUIRE(a.simplex(s) == b.simplex(s));
}

TEST_CASE("mesh(obj): a closed OBJ surface is filled", "[runtime3d][embryo]") {
  std::string err;
  auto k = mesh3d::mesh(write_file("octahedron.obj", kOctahedron), 300, &err);
  INFO(err);
  REQUIRE(k);
  check_embryo(*k, 300, 8.0);
  // Inward-facing input is turned outward; quads are fanned.
  std::string inward = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                       "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n";
  auto cube = mesh3d::mesh(write_file("cube_inward.obj", inward), 200, &err);
  INFO(err);
  REQUIRE(cube);
  REQUIRE_VALID(*cube);
}

TEST_CASE("mesh(obj): errors name the file and line", "[runtime3d][embryo]") {
  std::string err;
  auto expect = [&](const std::string& name, const std::string& text, const std::string& where,
                    const std::string& what) {
    std::string path = write_file(name, text);
    auto k = mesh3d::mesh(path, 100, &err);
    INFO(err);
    CHECK(!k);
    CHECK(err.find(path + where) == 0);
    CHECK(err.find(what) != std::string::npos);
  };
  std::string open_surface = kOctahedron;
  open_surface.resize(open_surface.rfind("f 1 4 6"));
  expect("open.obj", open_surface, ":", "not closed");
  expect("badv.obj", "v 1 2\n", ":1:", "three numbers");
  expect("badidx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", ":4:", "out of range");
  expect("badtok.obj", "v 0 0 0\nf 1 x 2\n", ":2:", "not a vertex index");
  expect("degenerate.obj", "v 0 0 0\nv 1 0 0\nf 1 2 2\n", ":3:", "repeats a vertex");
  expect("nofaces.obj", "v 0 0 0\n", ":", "no faces");
  std::string twisted = kOctahedron;
  twisted.replace(twisted.find("f 1 3 5"), 7, "f 3 1 5");
  expect("twisted.obj", twisted, ":", "same way");
  CHECK(!mesh3d::mesh("/nonexistent/x.obj", 100, &err));
  CHECK(err.find("cannot open") != std::string::npos);
}
