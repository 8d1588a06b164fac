// The series (frames + series.pvd), stats.csv, and atomic replacement: failures come back as
// messages naming the file, and never damage what was written before.
#include "io/atomic_file.h"
#include "io/series.h"
#include "io/stats_csv.h"
#include "io/text.h"

#include "io_test_util.h"

#include <catch2/catch.hpp>

#include <regex>

using namespace sds::io;
using namespace sds_io_test;

namespace {

std::vector<std::pair<std::string, std::string>> pvd_datasets(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::regex dataset("<DataSet timestep=\"([^\"]*)\" group=\"\" part=\"0\" file=\"([^\"]*)\"/>");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), dataset); it != std::sregex_iterator(); ++it)
    out.emplace_back((*it)[1], (*it)[2]);
  return out;
}

}  // namespace

TEST_CASE("text helpers", "[io]") {
  REQUIRE(number(0.1) == "0.1");
  REQUIRE(number(12) == "12");
  REQUIRE(number(1e-300) == "1e-300");
  REQUIRE(step_name(12) == "step_000012");
  REQUIRE(step_name(12345678) == "step_12345678");
  std::string b;
  append_base64(b, "Man", 3);
  append_base64(b, "Ma", 2);
  append_base64(b, "M", 1);
  REQUIRE(b == "TWFuTWE=TQ==");
  REQUIRE(base64_decode("TWFu") == "Man");
  REQUIRE(csv_field("a,b") == "\"a,b\"");
  REQUIRE(csv_field("say \"hi\"") == "\"say \"\"hi\"\"\"");
}

TEST_CASE("a series writes every format per frame and the pvd lists every frame", "[io][series]") {
  TempDir dir;
  PictureOptions picture;
  picture.color_by = "Bicoid";
  FrameSeries series(dir.path(), SeriesFormats{true, true, true}, picture);
  for (int k = 0; k < 4; ++k) {
    const Result r = series.write(grid_frame(4, 3, 0.1, 10 * k, 0.5 * k));
    INFO(r.message());
    REQUIRE(r.ok());
    const auto sets = pvd_datasets(read_file(dir / "series.pvd"));
    REQUIRE(sets.size() == std::size_t(k + 1));
    for (int j = 0; j <= k; ++j) {
      REQUIRE(sets[j].first == number(0.5 * j));
      REQUIRE(sets[j].second == "frames/" + step_name(10 * j) + ".vtu");
      REQUIRE(fs::exists(dir.path() / sets[j].second));
    }
  }
  for (const char* ext : {".vtu", ".svg", ".png"}) REQUIRE(fs::exists(series.frame_path(30, ext)));
  REQUIRE(parse_vtu(read_file(series.frame_path(20, ".vtu"))).piece_attributes.at("NumberOfPoints") == "20");
  // Writing a step again updates its entry instead of listing it twice.
  REQUIRE(series.write(grid_frame(4, 3, 0.1, 30, 1.75)).ok());
  const auto sets = pvd_datasets(read_file(dir / "series.pvd"));
  REQUIRE(sets.size() == 4);
  REQUIRE(sets.back().first == "1.75");
  REQUIRE(temporaries_in(dir.path()) == 0);
}

TEST_CASE("a failing frame write returns an error and keeps every earlier frame", "[io][series][atomic]") {
  TempDir dir;
  FrameSeries series(dir.path(), SeriesFormats{true, true, false});
  REQUIRE(series.write(grid_frame(3, 3, 0, 0, 0)).ok());
  REQUIRE(series.write(grid_frame(3, 3, 0, 1, 0.1)).ok());
  const std::string pvd_before = read_file(dir / "series.pvd");
  const std::string frame1_before = read_file(series.frame_path(1, ".vtu"));

  // A directory where step 2's .vtu should go: the rename over it fails.
  fs::create_directories(series.frame_path(2, ".vtu") / "blocker");
  Result r = Result::success();
  REQUIRE_NOTHROW(r = series.write(grid_frame(3, 3, 0, 2, 0.2)));
  REQUIRE_FALSE(r.ok());
  REQUIRE_THAT(r.message(), Catch::Contains("step_000002.vtu"));
  REQUIRE(read_file(dir / "series.pvd") == pvd_before);
  REQUIRE(read_file(series.frame_path(1, ".vtu")) == frame1_before);
  REQUIRE(pvd_datasets(pvd_before).size() == 2);
  REQUIRE(temporaries_in(dir.path()) == 0);

  // Rewriting an existing frame that fails (an invalid frame) leaves the old file as it was.
  Frame bad = grid_frame(3, 3, 0, 1, 0.1);
  bad.simplices[0][0] = -5;
  REQUIRE_FALSE(series.write(bad).ok());
  REQUIRE(read_file(series.frame_path(1, ".vtu")) == frame1_before);
}

TEST_CASE("writes into a missing directory fail with the file's name and the reason", "[io][atomic]") {
  TempDir dir;
  const fs::path missing = dir / "no/such/dir";
  const Frame f = grid_frame(2, 2);
  for (Result r : {write_vtu(f, missing / "a.vtu"), write_svg(f, missing / "a.svg"), write_png(f, missing / "a.png"),
                   write_file_atomically(missing / "a.txt", "x"), PvdSeries(missing / "s.pvd").add(0, "f.vtu")}) {
    REQUIRE_FALSE(r.ok());
    REQUIRE_THAT(r.message(), Catch::Contains((missing).string()) && Catch::Contains("No such file or directory"));
  }
  // A path through a regular file.
  REQUIRE(write_file_atomically(dir / "plain", "x").ok());
  const Result r = write_vtu(f, dir / "plain" / "a.vtu");
  REQUIRE_THAT(r.message(), Catch::Contains("Not a directory"));
  // A series whose output directory cannot be created.
  FrameSeries series(dir / "plain" / "out", SeriesFormats{});
  REQUIRE_THAT(series.write(f).message(), Catch::Contains("cannot create the directory"));
}

TEST_CASE("an atomic file replaces the target only on commit", "[io][atomic]") {
  TempDir dir;
  REQUIRE(write_file_atomically(dir / "t.txt", "old").ok());
  {
    AtomicFile file;
    REQUIRE(file.open(dir / "t.txt").ok());
    REQUIRE(file.temporary().filename().string().rfind("t.txt.tmp.", 0) == 0);
    REQUIRE(file.write("new, but abandoned").ok());
    REQUIRE(read_file(dir / "t.txt") == "old");
  }  // destroyed without commit
  REQUIRE(read_file(dir / "t.txt") == "old");
  REQUIRE(temporaries_in(dir.path()) == 0);

  AtomicFile file;
  REQUIRE(file.open(dir / "t.txt").ok());
  std::string big(3 << 20, 'x');  // bigger than the buffer
  REQUIRE(file.write("head").ok());
  REQUIRE(file.write(big).ok());
  REQUIRE(file.commit().ok());
  REQUIRE(read_file(dir / "t.txt") == "head" + big);
  REQUIRE_FALSE(file.write("after commit").ok());
}

TEST_CASE("stats.csv: a header and one whole row per append", "[io][stats]") {
  TempDir dir;
  StatsCsv stats(dir / "stats.csv", {"step", "time", "cells", "total Bicoid", "mean radius, um"});
  REQUIRE(stats.write_header().ok());
  REQUIRE(read_file(dir / "stats.csv") == "step,time,cells,total Bicoid,\"mean radius, um\"\n");
  REQUIRE(stats.append({0, 0, 100, 12.5, 0.5}).ok());
  REQUIRE(stats.append({10, 0.1, 104, 12.25, 0.49}).ok());
  REQUIRE(read_file(dir / "stats.csv") ==
          "step,time,cells,total Bicoid,\"mean radius, um\"\n0,0,100,12.5,0.5\n10,0.1,104,12.25,0.49\n");

  const Result wrong = stats.append({1, 2});
  REQUIRE_THAT(wrong.message(), Catch::Contains("a row of 2 values for 5 columns"));
  REQUIRE(stats.rows() == 2);

  // An append that cannot be written fails and leaves the file as it was; the row is kept and
  // written by the next append that succeeds.
  const std::string before = read_file(dir / "stats.csv");
  fs::rename(dir / "stats.csv", dir / "saved.csv");
  fs::create_directories(dir / "stats.csv" / "blocker");
  const Result r = stats.append({20, 0.2, 110, 12, 0.48});
  REQUIRE_FALSE(r.ok());
  REQUIRE_THAT(r.message(), Catch::Contains("stats.csv"));
  REQUIRE(temporaries_in(dir.path()) == 0);
  fs::remove_all(dir / "stats.csv");
  fs::rename(dir / "saved.csv", dir / "stats.csv");
  REQUIRE(read_file(dir / "stats.csv") == before);
  REQUIRE(stats.append({30, 0.3, 111, 11.5, 0.47}).ok());
  REQUIRE(read_file(dir / "stats.csv") == before + "20,0.2,110,12,0.48\n30,0.3,111,11.5,0.47\n");
}
