// Cell regions tile the organism; SVG and PNG pictures are well-formed and complete.
#include "io/picture.h"
#include "io/vtu.h"

#include "io_test_util.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <limits>
#include <regex>

using namespace sds::io;
using namespace sds_io_test;

namespace {

double polygon_area(const CellRegions& r, std::size_t p) {
  double a = 0;
  for (std::uint32_t i = r.start[p]; i < r.start[p + 1]; ++i) {
    const Point2 u = r.points[i], v = r.points[i + 1 == r.start[p + 1] ? r.start[p] : i + 1];
    a += u.x * v.y - u.y * v.x;
  }
  return a / 2;
}

double organism_area(const Frame& f) {
  double a = 0;
  for (const auto& s : f.simplices)
    a += std::abs((f.x[s[1]] - f.x[s[0]]) * (f.y[s[2]] - f.y[s[0]]) - (f.y[s[1]] - f.y[s[0]]) * (f.x[s[2]] - f.x[s[0]])) / 2;
  return a;
}

std::uint32_t big_endian(const std::string& s, std::size_t at) {
  return std::uint32_t(std::uint8_t(s[at])) << 24 | std::uint32_t(std::uint8_t(s[at + 1])) << 16 |
         std::uint32_t(std::uint8_t(s[at + 2])) << 8 | std::uint8_t(s[at + 3]);
}

}  // namespace

TEST_CASE("triangle centres: circumcentre when not obtuse, else centroid", "[io][picture]") {
  const Point2 c = triangle_centre({0, 0}, {2, 0}, {0, 2});  // right angle: hypotenuse midpoint
  REQUIRE(c.x == Approx(1));
  REQUIRE(c.y == Approx(1));
  const Point2 e = triangle_centre({0, 0}, {2, 0}, {1, std::sqrt(3.0)});
  REQUIRE(e.x == Approx(1));
  REQUIRE(e.y == Approx(1 / std::sqrt(3.0)));
  const Point2 o = triangle_centre({0, 0}, {4, 0}, {2, 0.5});  // obtuse
  REQUIRE(o.x == Approx(2));
  REQUIRE(o.y == Approx(0.5 / 3));
  const Point2 d = triangle_centre({0, 0}, {1, 1}, {2, 2});  // degenerate
  REQUIRE(d.x == Approx(1));
}

TEST_CASE("cell regions tile the organism, one positive polygon per cell", "[io][picture]") {
  for (double jitter : {0.0, 0.1, 0.2}) {
    Frame f = grid_frame(7, 5, jitter);
    // Reverse some triangles: the regions must not depend on the input orientation.
    std::swap(f.simplices[3][1], f.simplices[3][2]);
    const CellRegions r = cell_regions_2d(f);
    REQUIRE(r.polygon_count() == f.cell_count());
    double total = 0;
    for (std::size_t p = 0; p < r.polygon_count(); ++p) {
      REQUIRE(r.cell[p] == std::int32_t(p));
      const double a = polygon_area(r, p);
      INFO("cell " << p << " jitter " << jitter);
      REQUIRE(a > 0);
      total += a;
    }
    REQUIRE(total == Approx(organism_area(f)).epsilon(1e-12));
  }
}

TEST_CASE("an isolated cell is a disk; a bow-tie vertex gets one polygon per fan", "[io][picture]") {
  Frame f;
  f.x = {0, 1, 0, -1, 0, 5};
  f.y = {0, 0, 1, 0, -1, 5};
  f.radius = {1, 1, 1, 1, 1, 0.7};
  f.simplices = {{0, 1, 2, -1}, {0, 3, 4, -1}};  // two triangles meeting at cell 0 only
  const CellRegions r = cell_regions_2d(f);
  int of_cell0 = 0;
  for (std::size_t p = 0; p < r.polygon_count(); ++p) of_cell0 += r.cell[p] == 0;
  REQUIRE(of_cell0 == 2);
  REQUIRE(r.cell.back() == 5);
  REQUIRE(polygon_area(r, r.polygon_count() - 1) == Approx(8 * 0.7 * 0.7 * std::sin(M_PI / 8)));
}

TEST_CASE("the SVG is well-formed XML with one region per cell, a colour bar and the step", "[io][picture]") {
  TempDir dir;
  const Frame f = grid_frame(8, 6, 0.15, 42, 2.5);
  PictureOptions o;
  o.color_by = "Bicoid";
  o.title = "gap <genes>";
  REQUIRE(write_svg(f, dir / "p.svg", o).ok());
  const std::string svg = read_file(dir / "p.svg");
  const std::regex cell_path("<path class=\"cell\"");
  REQUIRE(std::size_t(std::distance(std::sregex_iterator(svg.begin(), svg.end(), cell_path), std::sregex_iterator())) ==
          f.cell_count());
  REQUIRE(svg.find("step 42") != std::string::npos);
  REQUIRE(svg.find("t = 2.5") != std::string::npos);
  REQUIRE(svg.find(">Bicoid</text>") != std::string::npos);
  REQUIRE(svg.find("url(#colormap)") != std::string::npos);
  REQUIRE(svg.find("gap &lt;genes&gt;") != std::string::npos);
  const std::string cmd = "python3 -c \"import sys, xml.etree.ElementTree as E; r = E.parse(sys.argv[1]).getroot(); "
                          "n = sum(1 for p in r.iter('{http://www.w3.org/2000/svg}path') if p.get('class') == 'cell'); "
                          "sys.exit(0 if n == " + std::to_string(f.cell_count()) + " else 1)\" " + (dir / "p.svg").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
}

TEST_CASE("colour by an Int32 array, a fixed range, and an unknown array", "[io][picture]") {
  TempDir dir;
  const Frame f = grid_frame(3, 3);
  PictureOptions o;
  o.color_by = "tissue";
  o.range_min = 0;
  o.range_max = 2;
  Scene s;
  REQUIRE(build_scene(f, o, s).ok());
  REQUIRE(s.fill.size() == f.cell_count());
  REQUIRE(hex(s.fill[0]) == hex(kViridis.front()));  // tissue 0
  REQUIRE(hex(s.fill[2]) == hex(kViridis.back()));   // tissue 2
  REQUIRE(s.ticks.front().second == "0");
  REQUIRE(s.ticks.back().second == "2");
  o.color_by = "Nope";
  const Result r = write_svg(f, dir / "x.svg", o);
  REQUIRE_FALSE(r.ok());
  REQUIRE_THAT(r.message(), Catch::Contains("x.svg") && Catch::Contains("no point array named 'Nope'"));
  REQUIRE_FALSE(write_png(tet_frame(), dir / "t.png").ok());  // pictures are 2D only
  REQUIRE(temporaries_in(dir.path()) == 0);
}

TEST_CASE("the PNG has the signature and the requested size", "[io][picture]") {
  TempDir dir;
  const Frame f = grid_frame(12, 8, 0.2, 10, 0.5);
  PictureOptions o;
  o.color_by = "Bicoid";
  o.width = 640;
  o.height = 400;
  REQUIRE(write_png(f, dir / "p.png", o).ok());
  const std::string png = read_file(dir / "p.png");
  REQUIRE(png.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  REQUIRE(png.substr(12, 4) == "IHDR");
  REQUIRE(big_endian(png, 16) == 640);
  REQUIRE(big_endian(png, 20) == 400);
  REQUIRE(temporaries_in(dir.path()) == 0);
}

TEST_CASE("a frame with non-finite values still gives pictures (or a clean error), never a crash", "[io][picture]") {
  TempDir dir;
  Frame f = grid_frame(4, 4, 0.1);
  f.x[7] = std::numeric_limits<double>::quiet_NaN();
  f.y[3] = std::numeric_limits<double>::infinity();
  f.point_data[0].values[5] = std::numeric_limits<double>::quiet_NaN();
  PictureOptions o;
  o.color_by = "Bicoid";
  Result svg = Result::success(), png = Result::success();
  REQUIRE_NOTHROW(svg = write_svg(f, dir / "n.svg", o));
  REQUIRE_NOTHROW(png = write_png(f, dir / "n.png", o));
  INFO(svg.message() << " / " << png.message());
  REQUIRE(svg.ok());
  REQUIRE(png.ok());
  const std::string cmd = "python3 -c \"import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])\" " + (dir / "n.svg").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  REQUIRE(write_vtu(f, dir / "n.vtu").ok());
  REQUIRE(std::isnan(parse_vtu(read_file(dir / "n.vtu")).find("Points", "Points")->as<double>()[21]));
}
