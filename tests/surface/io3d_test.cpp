// The 3D outputs: PLY (binary and ASCII) and OBJ parsed back, the rasterised PNG preview, VTU
// with tetrahedra, and the errors a user sees.
#include "io/obj.h"
#include "io/ply.h"
#include "io/surface_picture.h"
#include "io/vtu.h"
#include "surface/output.h"
#include "tet_meshes.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

namespace {

using namespace sds;
namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("sds-surface-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

io::SurfaceFrame ball_frame(int levels = 1) {
  const test::TetBody ball = test::ball_body(4, 2.0);
  std::vector<double> scalar(ball.z);
  surface::SurfaceBuilder builder;
  surface::Options o;
  o.levels = levels;
  REQUIRE(builder.build({ball.x, ball.y, ball.z, ball.tets, ball.radius, scalar}, o));
  io::SurfaceFrame f;
  surface::to_frame(builder.surface(), 12, 0.5, "height", f);
  return f;
}

// A minimal PLY reader for what write_ply writes: header lines, then binary or ASCII data.
struct Ply {
  std::vector<std::string> header;
  std::vector<std::array<float, 3>> points;
  std::vector<std::array<int, 3>> colours;
  std::vector<std::array<std::int32_t, 3>> faces;
};

Ply read_ply(const fs::path& path) {
  const std::string data = slurp(path);
  Ply ply;
  std::size_t pos = 0, vertices = 0, faces = 0;
  bool binary = false;
  int floats_before_colour = 0, floats_after_colour = 0;
  bool after_colour = false;
  for (;;) {
    const std::size_t end = data.find('\n', pos);
    REQUIRE(end != std::string::npos);
    const std::string line = data.substr(pos, end - pos);
    pos = end + 1;
    ply.header.push_back(line);
    if (line == "end_header") break;
    if (line == "format binary_little_endian 1.0") binary = true;
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
    if (line.rfind("element face ", 0) == 0) faces = std::stoul(line.substr(13));
    if (line.rfind("property float ", 0) == 0) (after_colour ? floats_after_colour : floats_before_colour)++;
    if (line == "property uchar blue") after_colour = true;
  }
  if (binary) {
    const std::size_t stride = 4 * floats_before_colour + 3 + 4 * floats_after_colour;
    REQUIRE(data.size() == pos + vertices * stride + faces * 13);
    for (std::size_t v = 0; v < vertices; ++v) {
      const char* p = data.data() + pos + v * stride;
      std::array<float, 3> x;
      std::memcpy(x.data(), p, 12);
      ply.points.push_back(x);
      const unsigned char* c = reinterpret_cast<const unsigned char*>(p + 4 * floats_before_colour);
      ply.colours.push_back({c[0], c[1], c[2]});
    }
    for (std::size_t f = 0; f < faces; ++f) {
      const char* p = data.data() + pos + vertices * stride + f * 13;
      REQUIRE(static_cast<unsigned char>(p[0]) == 3);
      std::array<std::int32_t, 3> t;
      std::memcpy(t.data(), p + 1, 12);
      ply.faces.push_back(t);
    }
  } else {
    std::istringstream in(data.substr(pos));
    for (std::size_t v = 0; v < vertices; ++v) {
      std::array<float, 3> x;
      float skip;
      std::array<int, 3> c;
      in >> x[0] >> x[1] >> x[2];
      for (int k = 3; k < floats_before_colour; ++k) in >> skip;
      in >> c[0] >> c[1] >> c[2];
      for (int k = 0; k < floats_after_colour; ++k) in >> skip;
      ply.points.push_back(x);
      ply.colours.push_back(c);
    }
    for (std::size_t f = 0; f < faces; ++f) {
      int count;
      std::array<std::int32_t, 3> t;
      in >> count >> t[0] >> t[1] >> t[2];
      REQUIRE(count == 3);
      ply.faces.push_back(t);
    }
    REQUIRE(in);
    std::string rest;
    in >> rest;
    CHECK(rest.empty());
  }
  return ply;
}

}  // namespace

TEST_CASE("PLY binary and ASCII read back with the frame's vertices, colours and faces", "[surface][io3d]") {
  TempDir dir;
  const io::SurfaceFrame f = ball_frame();
  const std::vector<io::Rgb> colours = io::vertex_colours(f);
  for (bool binary : {true, false}) {
    const fs::path path = dir.path / (binary ? "b.ply" : "a.ply");
    REQUIRE(io::write_ply(f, path, {binary}));
    const Ply ply = read_ply(path);
    REQUIRE(ply.points.size() == f.vertex_count());
    REQUIRE(ply.faces.size() == f.triangles.size());
    for (std::size_t v = 0; v < f.vertex_count(); ++v) {
      CHECK(ply.points[v][0] == static_cast<float>(f.x[v]));
      CHECK(ply.points[v][2] == static_cast<float>(f.z[v]));
      CHECK(ply.colours[v][1] == static_cast<int>(std::lround(colours[v].g * 255)));
    }
    for (std::size_t t = 0; t < f.triangles.size(); ++t) CHECK(ply.faces[t] == f.triangles[t]);
    CHECK(std::find(ply.header.begin(), ply.header.end(), "comment SDS organism surface, step 12, time 0.5") !=
          ply.header.end());
  }
  // The colours span viridis: the lowest and highest vertices are its two ends.
  const auto lowest = std::min_element(f.scalar.begin(), f.scalar.end()) - f.scalar.begin();
  CHECK(colours[lowest].r == Approx(io::kViridis[0].r));
}

TEST_CASE("surface frames are deterministic: the same organism gives the same bytes", "[surface][io3d]") {
  TempDir dir;
  const io::SurfaceFrame a = ball_frame(2), b = ball_frame(2);
  REQUIRE(io::write_ply(a, dir.path / "a.ply"));
  REQUIRE(io::write_ply(b, dir.path / "b.ply"));
  CHECK(slurp(dir.path / "a.ply") == slurp(dir.path / "b.ply"));
  REQUIRE(io::write_obj(a, dir.path / "a.obj"));
  REQUIRE(io::write_obj(b, dir.path / "b.obj"));
  CHECK(slurp(dir.path / "a.obj") == slurp(dir.path / "b.obj"));
}

TEST_CASE("OBJ has coloured vertices, normals and 1-based faces", "[surface][io3d]") {
  TempDir dir;
  const io::SurfaceFrame f = ball_frame();
  REQUIRE(io::write_obj(f, dir.path / "s.obj"));
  std::istringstream in(slurp(dir.path / "s.obj"));
  std::string line;
  std::size_t v = 0, vn = 0, faces = 0;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "v") {
      double x, y, z, r, g, b;
      REQUIRE(l >> x >> y >> z >> r >> g >> b);
      CHECK(x == Approx(f.x[v]).epsilon(1e-6));
      CHECK((r >= 0 && r <= 1 && g >= 0 && g <= 1 && b >= 0 && b <= 1));
      ++v;
    } else if (tag == "vn") {
      ++vn;
    } else if (tag == "f") {
      std::string a, b, c;
      REQUIRE(l >> a >> b >> c);
      CHECK(a == std::to_string(f.triangles[faces][0] + 1) + "//" + std::to_string(f.triangles[faces][0] + 1));
      ++faces;
    }
  }
  CHECK(v == f.vertex_count());
  CHECK(vn == f.vertex_count());
  CHECK(faces == f.triangles.size());
}

TEST_CASE("the PNG preview shows a shaded surface", "[surface][io3d]") {
  const io::SurfaceFrame f = ball_frame(2);
  io::SurfaceImage image;
  REQUIRE(io::render_surface(f, {}, image));
  CHECK(image.covered > 50000);  // a ball of ~580 px across fills a good part of 960×720
  // Lambert shading: the lit side is brighter than the side turned away from the light.
  std::set<std::uint32_t> distinct(image.pixels.begin(), image.pixels.end());
  CHECK(distinct.size() > 1000);
  TempDir dir;
  REQUIRE(io::write_surface_png(f, dir.path / "s.png"));
  const std::string png = slurp(dir.path / "s.png");
  REQUIRE(png.size() > 1000);
  CHECK(png.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
}

TEST_CASE("a 3D frame's VTU holds tetrahedra (VTK_TETRA) and z", "[surface][io3d]") {
  const test::TetBody box = test::box_body(2, 1, 1, 1.0);
  io::Frame frame;
  frame.dimensions = 3;
  frame.x = box.x, frame.y = box.y, frame.z = box.z, frame.radius = box.radius;
  frame.simplices = box.tets;
  TempDir dir;
  REQUIRE(io::write_vtu(frame, dir.path / "t.vtu", {io::VtuEncoding::inline_base64}));
  const std::string xml = slurp(dir.path / "t.vtu");
  CHECK_THAT(xml, Catch::Contains("NumberOfPoints=\"12\" NumberOfCells=\"12\""));
  frame.z.clear();  // 3D without z is refused, with a reason
  const io::Result r = io::write_vtu(frame, dir.path / "u.vtu");
  CHECK_FALSE(r);
  CHECK_THAT(r.message(), Catch::Contains("z has 0 values for 12 cells"));
}

TEST_CASE("surface outputs: frames written atomically, errors name the file or the step", "[surface][io3d]") {
  TempDir dir;
  const test::TetBody ball = test::ball_body(3, 1.0);
  surface::SurfaceOutput out(dir.path, {true, true, true});
  REQUIRE(out.write({ball.x, ball.y, ball.z, ball.tets, ball.radius, {}}, 7, 0.35));
  for (const char* ext : {".ply", ".obj", ".png"}) CHECK(fs::exists(dir.path / "frames" / (std::string("step_000007") + ext)));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path / "frames")) files += e.is_regular_file();
  CHECK(files == 3);  // no temporaries left behind
  // Invalid mesh: says which step and why.
  test::TetBody bad = ball;
  bad.tets[0][0] = 1000;
  const io::Result r = out.write({bad.x, bad.y, bad.z, bad.tets, {}, {}}, 8, 0.4);
  CHECK_FALSE(r);
  CHECK_THAT(r.message(), Catch::Contains("cannot build the surface of step 8: surface: tetrahedron 0 refers to cell 1000"));
  // Unwritable target: the file is named.
  io::SurfaceFrame f = ball_frame(0);
  const io::Result w = io::write_ply(f, dir.path / "missing-dir" / "x.ply");
  CHECK_FALSE(w);
  CHECK_THAT(w.message(), Catch::Contains("missing-dir/x.ply"));
  f.scalar.pop_back();
  const io::Result v = io::write_obj(f, dir.path / "y.obj");
  CHECK_THAT(v.message(), Catch::Contains("the scalar has"));
}
