// Quality embryos (runtime/mesh/fill.h, outline.h): every 2D shape filled with well-shaped
// triangles at about the requested cell count, boundary on the shape, radii at rest length;
// outline files parsed tolerantly with file:line errors.
#include "helpers.h"

#include "mesh/fill.h"
#include "mesh/outline.h"

#include <chrono>
#include <cstdio>

using namespace sds;
using namespace sds::test;

namespace {

double seg_dist(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  Eigen::Vector2d d = b - a;
  double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

double dist_to_outline(const mesh::Outline& o, const Eigen::Vector2d& p) {
  double best = INFINITY;
  for (const auto& l : o.loops)
    for (std::size_t i = 0; i < l.size(); ++i) best = std::min(best, seg_dist(p, l[i], l[(i + 1) % l.size()]));
  return best;
}

double complex_area(const Complex& k) {
  double a = 0;
  for (SimplexIndex s : k.simplices()) a += k.signed_volume(s);
  return a;
}

// The checks every quality embryo must pass.
void check_embryo(const Complex& k, const mesh::Outline& shape, std::int64_t cells, double chord_tolerance) {
  require_valid(k);
  const double n = double(k.cell_count());
  INFO("requested " << cells << ", got " << n);
  // Tiny embryos are mostly boundary: their count and rest lengths are coarser.
  const bool tiny = cells < 100;
  CHECK(std::abs(n - double(cells)) <= (tiny ? 0.15 : 0.10) * double(cells));
  mesh::Quality q = mesh::measure(k);
  INFO("min angle " << q.min_angle << ", mean min angle " << q.mean_min_angle << ", valence interior "
                    << q.min_valence_interior << ".." << q.max_valence_interior << ", boundary "
                    << q.min_valence_boundary << ".." << q.max_valence_boundary << ", rest error mean "
                    << q.mean_rest_error << " p95 " << q.p95_rest_error << " max " << q.max_rest_error);
  CHECK(q.min_angle >= 20.0);
  CHECK(q.mean_min_angle >= (tiny ? 40.0 : 45.0));
  CHECK(q.max_valence_interior <= 9);
  CHECK(q.mean_rest_error < (tiny ? 0.15 : 0.05));
  CHECK(q.p95_rest_error < (tiny ? 0.3 : 0.2));
  // The boundary follows the shape: every boundary cell lies on the outline, and the meshed
  // area is the shape's (up to the chords of curved boundaries).
  double spacing = std::sqrt(shape.area() / n);
  for (CellIndex c : k.cells())
    if (k.on_boundary(c)) {
      INFO("boundary cell at " << k.pos2(c).transpose());
      REQUIRE(dist_to_outline(shape, k.pos2(c)) < 1e-3 * spacing);
    }
  CHECK(std::abs(complex_area(k) - shape.area()) <= chord_tolerance * shape.area());
  // Every cell is inside the shape.
  for (CellIndex c : k.cells()) REQUIRE((mesh::contains(shape, k.pos2(c)) || dist_to_outline(shape, k.pos2(c)) < 1e-3 * spacing));
}

const char* kU = R"(# a U: two arms joined at the bottom
-6 -5
6 -5
6 6
2 6
2 -1
-2 -1
-2 6
-6 6
)";

}  // namespace

TEST_CASE("embryo: disk, ellipse and rect at several sizes", "[runtime][embryo]") {
  for (std::int64_t cells : {30, 400, 5000}) {
    INFO("cells " << cells);
    {
      mesh::Outline shape = mesh::disk_outline(10, 0.02);
      check_embryo(mesh::disk(10, cells), shape, cells, cells < 100 ? 0.05 : 0.01);
    }
    {
      mesh::Outline shape = mesh::ellipse_outline(12, 4, 0.02);
      check_embryo(mesh::ellipse(12, 4, cells), shape, cells, cells < 100 ? 0.06 : 0.01);
    }
    {
      mesh::Outline shape = mesh::rect_outline(20, 6, 0);
      Complex k = mesh::rect(20, 6, cells);
      check_embryo(k, shape, cells, 1e-9);
      // The corners are cells.
      for (const auto& corner : shape.loops[0]) {
        bool found = false;
        for (CellIndex c : k.cells()) found |= (k.pos2(c) - corner).norm() < 1e-12;
        CHECK(found);
      }
    }
  }
}

TEST_CASE("embryo: a U outline and an outline with a hole", "[runtime][embryo]") {
  mesh::Outline u;
  std::string err;
  REQUIRE(mesh::parse_outline(kU, "u.txt", u, &err));
  REQUIRE(u.loops.size() == 1);
  CHECK(u.area() == Approx(12 * 11 - 4 * 7));
  check_embryo(mesh::fill(u, 600), u, 600, 1e-9);

  mesh::Outline ring;
  REQUIRE(mesh::parse_outline("-5 -5\n5 -5\n5 5\n-5 5\n\n-2 -2\n-2 2\n2 2\n2 -2\n", "ring.txt", ring, &err));
  REQUIRE(ring.loops.size() == 2);
  CHECK(ring.area() == Approx(100 - 16));
  Complex k = mesh::fill(ring, 500);
  check_embryo(k, ring, 500, 1e-9);
  for (CellIndex c : k.cells()) REQUIRE(!(std::abs(k.pos2(c).x()) < 1.99 && std::abs(k.pos2(c).y()) < 1.99));
}

TEST_CASE("embryo: radii put edges at their rest length", "[runtime][embryo]") {
  Complex k = mesh::disk(5, 300);
  mesh::Quality q = mesh::measure(k);
  CHECK(q.mean_rest_error < 0.05);
  // Without set_rest_radii (all radii equal to half the mean edge) the error is larger.
  for (CellIndex c : k.cells()) k.set_radius(c, 0.01);
  CHECK(mesh::measure(k).mean_rest_error > 0.9);
  mesh::set_rest_radii(k);
  CHECK(mesh::measure(k).mean_rest_error == Approx(q.mean_rest_error).margin(1e-9));
}

TEST_CASE("embryo: the same request gives the same complex", "[runtime][embryo]") {
  auto state = [](const Complex& k) {
    std::vector<double> s;
    for (CellIndex c : k.cells()) s.insert(s.end(), {k.pos2(c).x(), k.pos2(c).y(), k.radius(c)});
    for (SimplexIndex t : k.simplices())
      for (int i = 0; i < 3; ++i) s.push_back(k.simplex(t)[i]);
    return s;
  };
  REQUIRE(state(mesh::ellipse(7, 3, 800)) == state(mesh::ellipse(7, 3, 800)));
}

TEST_CASE("outline: tolerant formats", "[runtime][embryo][outline]") {
  mesh::Outline o;
  std::string err;
  // Commas, tabs, CRLF, comments, a closing vertex repeating the first, repeated vertices,
  // clockwise order, a z column.
  REQUIRE(mesh::parse_outline("\xEF\xBB\xBF# square\r\n0,0\r\n0\t4 // left\r\n4 4 1\r\n4 4\r\n4 0\r\n0 0\r\n", "s.txt", o, &err));
  REQUIRE(o.loops.size() == 1);
  CHECK(o.loops[0].size() == 4);
  CHECK(o.area() == Approx(16));
  // Normalized to counter-clockwise.
  double a = 0;
  for (std::size_t i = 0; i < 4; ++i) a += o.loops[0][i].x() * o.loops[0][(i + 1) % 4].y() - o.loops[0][(i + 1) % 4].x() * o.loops[0][i].y();
  CHECK(a > 0);
  // OBJ with and without l lines.
  REQUIRE(mesh::parse_outline("o shape\nv 0 0 0\nv 3 0 0\nv 3 3 0\nv 0 3 0\nl 1 2 3 4 1\n", "s.obj", o, &err));
  CHECK(o.area() == Approx(9));
  REQUIRE(mesh::parse_outline("v 0 0\nv 2 0\nv 0 2\n", "t.obj", o, &err));
  CHECK(o.area() == Approx(2));
  REQUIRE(mesh::parse_outline("v 0 0\nv 2 0\nv 0 2\nl -3 -2 -1\n", "t.obj", o, &err));
  CHECK(o.area() == Approx(2));
}

TEST_CASE("outline: bad input gives file:line errors", "[runtime][embryo][outline]") {
  auto fails = [](const char* text, const std::string& expect) {
    mesh::Outline o;
    std::string err;
    bool ok = mesh::parse_outline(text, "bad.txt", o, &err);
    INFO("error: " << err);
    CHECK(!ok);
    CHECK(err.find(expect) != std::string::npos);
  };
  fails("0 0\n1 x\n1 1\n", "bad.txt:2: 'x' is not a number");
  fails("0 0\n1\n1 1\n", "bad.txt:2: a vertex needs two coordinates");
  fails("0 0\n1 0\nnan 1\n", "bad.txt:3: vertex coordinates must be finite");
  fails("# nothing\n", "bad.txt: the outline has no vertices");
  fails("0 0\n1 1\n", "bad.txt:1: outline loop 1 has 2 distinct vertices");
  fails("0 0\n1 1\n2 2\n", "bad.txt:1: outline loop 1 encloses no area");
  fails("0 0\n3 2\n3 0\n0 3\n", "bad.txt:3: the outline intersects itself: edge 1 of loop 1 (the edge from line 1) and edge 3");
  fails("0 0\n4 0\n4 4\n0 4\n\n2 2\n6 2\n6 3\n", "the outline intersects itself");
  fails("0 0\n2 2\n2 0\n0 2\n", "the outline intersects itself");  // a bow-tie of zero net area
  fails("v 0 0\nv 1 0\nl 1 5\n", "bad.txt:3: vertex index 5 is out of range");
  fails("0 0\nv 1 0\n", "bad.txt:2: an OBJ line");
  fails("-1e308 -1e308\n1e308 -1e308\n1e308 1e308\n", "the outline's coordinates are too large");
  mesh::Outline o;
  std::string err;
  CHECK(!mesh::read_outline("/nonexistent/outline.txt", o, &err));
  CHECK(err.find("/nonexistent/outline.txt: cannot open") != std::string::npos);
}

TEST_CASE("outline: one long diagonal edge among many short ones keeps the crossing grid small", "[runtime][embryo][outline]") {
  // A closed zigzag of 20,000 short steps along the x axis, closed by one edge back across the
  // whole extent at 45 degrees: the long edge's box covered 4096^2 grid cells (over a GB of
  // buckets) before the grid size followed the edges' boxes. It is simple, so it must parse;
  // the crossing found when a vertex is moved onto the long edge must be reported the same way
  // every time.
  std::string text;
  const int steps = 20000;
  for (int i = 0; i <= steps; ++i) text += std::to_string(i) + " " + std::to_string(i % 2 ? 0.5 : 0.0) + "\n";
  text += std::to_string(steps / 2) + " " + std::to_string(steps / 2) + "\n";
  mesh::Outline o;
  std::string err;
  CHECK(mesh::parse_outline(text, "zigzag.txt", o, &err));
  INFO("error: " << err);
  std::string crossing = text + std::to_string(steps / 4) + " -5\n";  // the closing edges now cross the zigzag
  mesh::Outline bad;
  std::string first, second;
  CHECK(!mesh::parse_outline(crossing, "zigzag.txt", bad, &first));
  CHECK(!mesh::parse_outline(crossing, "zigzag.txt", bad, &second));
  CHECK(first.find("intersects itself") != std::string::npos);
  CHECK(first == second);
}

TEST_CASE("embryo: 10^6-cell disk", "[.][bench][embryo]") {
  for (std::int64_t cells : {100000, 1000000}) {
    auto t0 = std::chrono::steady_clock::now();
    mesh::FillReport rep;
    Complex k = mesh::disk(100, cells, &rep);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    mesh::Quality q = mesh::measure(k);
    std::printf("disk %lld cells: %zu cells in %.2f s (spacing %.4g, %lld Steiner points), min angle %.1f, "
                "valence interior %zu..%zu, rest error mean %.3f\n",
                (long long)cells, k.cell_count(), secs, rep.spacing, (long long)rep.steiner, q.min_angle,
                q.min_valence_interior, q.max_valence_interior, q.mean_rest_error);
  }
}
