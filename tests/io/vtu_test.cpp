// VTU frames read back: points, connectivity, orientation, every array with its values.
#include "io/vtu.h"

#include "io_test_util.h"

#include <catch2/catch.hpp>

#include <chrono>

using namespace sds::io;
using namespace sds_io_test;

namespace {

void check_frame_round_trip(const Frame& f, const Vtu& v) {
  REQUIRE(v.file_attributes.at("type") == "UnstructuredGrid");
  REQUIRE(v.file_attributes.at("header_type") == "UInt64");
  REQUIRE(v.file_attributes.at("byte_order") == "LittleEndian");
  REQUIRE(std::stoul(v.piece_attributes.at("NumberOfPoints")) == f.cell_count());
  REQUIRE(std::stoul(v.piece_attributes.at("NumberOfCells")) == f.simplices.size());

  const VtuArray* points = v.find("Points", "Points");
  REQUIRE(points);
  REQUIRE(points->attributes.at("NumberOfComponents") == "3");
  const std::vector<double> p = points->as<double>();
  REQUIRE(p.size() == 3 * f.cell_count());
  for (std::size_t i = 0; i < f.cell_count(); ++i) {
    REQUIRE(p[3 * i] == f.x[i]);
    REQUIRE(p[3 * i + 1] == f.y[i]);
    REQUIRE(p[3 * i + 2] == (f.z.empty() ? 0.0 : f.z[i]));
  }

  const int k = f.dimensions + 1;
  const auto conn = v.find("Cells", "connectivity")->as<std::int32_t>();
  const auto offsets = v.find("Cells", "offsets")->as<std::int64_t>();
  const auto types = v.find("Cells", "types")->as<std::uint8_t>();
  REQUIRE(conn.size() == f.simplices.size() * k);
  REQUIRE(offsets.size() == f.simplices.size());
  REQUIRE(types.size() == f.simplices.size());
  for (std::size_t s = 0; s < f.simplices.size(); ++s) {
    REQUIRE(types[s] == (f.dimensions == 2 ? 5 : 10));
    REQUIRE(offsets[s] == std::int64_t(s + 1) * k);
    for (int j = 0; j < k; ++j) REQUIRE(conn[s * k + j] == f.simplices[s][j]);
    INFO("simplex " << s);
    REQUIRE(signed_measure(p, &conn[s * k], f.dimensions) > 0);
  }

  REQUIRE(v.find("PointData", "radius")->as<double>() == f.radius);
  REQUIRE(v.find("PointData", "radius")->attributes.at("type") == "Float64");
  for (const NamedArray& a : f.point_data) {
    const VtuArray* r = v.find("PointData", a.name);
    REQUIRE(r);
    REQUIRE(r->attributes.at("type") == "Float64");
    REQUIRE(r->as<double>() == a.values);
  }
  for (const NamedIntArray& a : f.int_point_data) {
    const VtuArray* r = v.find("PointData", a.name);
    REQUIRE(r);
    REQUIRE(r->attributes.at("type") == "Int32");
    REQUIRE(r->as<std::int32_t>() == a.values);
  }
  REQUIRE(v.find("FieldData", "TimeValue")->as<double>() == std::vector<double>{f.time});
  REQUIRE(v.find("FieldData", "Step")->as<std::int64_t>() == std::vector<std::int64_t>{f.step});
}

}  // namespace

TEST_CASE("a 2D frame written as appended raw VTU reads back exactly", "[io][vtu]") {
  TempDir dir;
  const Frame f = grid_frame(6, 4, 0.2, 120, 6.25);
  REQUIRE(write_vtu(f, dir / "f.vtu").ok());
  const std::string text = read_file(dir / "f.vtu");
  REQUIRE(text.find("encoding=\"raw\"") != std::string::npos);
  check_frame_round_trip(f, parse_vtu(text));
  REQUIRE(temporaries_in(dir.path()) == 0);
}

TEST_CASE("a 2D frame written as inline base64 VTU reads back exactly", "[io][vtu]") {
  TempDir dir;
  const Frame f = grid_frame(5, 5, 0.2, 3, 0.1);
  REQUIRE(write_vtu(f, dir / "f.vtu", VtuOptions{VtuEncoding::inline_base64}).ok());
  const std::string text = read_file(dir / "f.vtu");
  REQUIRE(text.find("AppendedData") == std::string::npos);
  REQUIRE(text.find("format=\"binary\"") != std::string::npos);
  check_frame_round_trip(f, parse_vtu(text));
}

TEST_CASE("a 3D frame is written as tetrahedra", "[io][vtu]") {
  TempDir dir;
  const Frame f = tet_frame();
  for (VtuEncoding e : {VtuEncoding::appended_raw, VtuEncoding::inline_base64}) {
    REQUIRE(write_vtu(f, dir / "t.vtu", VtuOptions{e}).ok());
    check_frame_round_trip(f, parse_vtu(read_file(dir / "t.vtu")));
  }
}

TEST_CASE("an empty frame and names needing escapes are written", "[io][vtu]") {
  TempDir dir;
  Frame empty;
  REQUIRE(write_vtu(empty, dir / "e.vtu").ok());
  const Vtu v = parse_vtu(read_file(dir / "e.vtu"));
  REQUIRE(v.piece_attributes.at("NumberOfPoints") == "0");
  REQUIRE(v.find("Points", "Points")->bytes.empty());

  Frame f = grid_frame(1, 1);
  f.point_data.push_back({"a<b & \"c\"", {1, 2, 3, 4}});
  REQUIRE(write_vtu(f, dir / "n.vtu").ok());
  const std::string text = read_file(dir / "n.vtu");
  REQUIRE(text.find("Name=\"a&lt;b &amp; &quot;c&quot;\"") != std::string::npos);
  REQUIRE(parse_vtu(text).find("PointData", "a&lt;b &amp; &quot;c&quot;")->as<double>() ==
          std::vector<double>{1, 2, 3, 4});
}

TEST_CASE("invalid frames are refused with a message, nothing written", "[io][vtu]") {
  TempDir dir;
  Frame f = grid_frame(2, 2);
  f.simplices[1][2] = 99;
  Result r = write_vtu(f, dir / "bad.vtu");
  REQUIRE_FALSE(r.ok());
  REQUIRE_THAT(r.message(), Catch::Contains("bad.vtu") && Catch::Contains("refers to cell 99"));
  REQUIRE_FALSE(fs::exists(dir / "bad.vtu"));

  f = grid_frame(2, 2);
  f.point_data[0].values.pop_back();
  REQUIRE_THAT(write_vtu(f, dir / "bad.vtu").message(), Catch::Contains("'Bicoid' has 8 values for 9 cells"));
  f = grid_frame(2, 2);
  f.int_point_data[0].name = "Bicoid";
  REQUIRE_THAT(write_vtu(f, dir / "bad.vtu").message(), Catch::Contains("two point arrays are named 'Bicoid'"));
  f.dimensions = 4;
  REQUIRE_THAT(write_vtu(f, dir / "bad.vtu").message(), Catch::Contains("dimensions is 4"));
  REQUIRE(temporaries_in(dir.path()) == 0);
}

TEST_CASE("a big frame is written quickly", "[io][vtu]") {
  TempDir dir;
  const Frame f = grid_frame(400, 250);  // 100k cells, 200k triangles
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(write_vtu(f, dir / "big.vtu").ok());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO("100k cells (" << fs::file_size(dir / "big.vtu") / 1000000.0 << " MB) written in " << s * 1000 << " ms");
  CHECK(s < 5.0);  // ~20 ms on the dev machine; generous for a loaded CI box
  REQUIRE(parse_vtu(read_file(dir / "big.vtu")).find("Points", "Points")->bytes.size() == 3 * 8 * f.cell_count());
}
