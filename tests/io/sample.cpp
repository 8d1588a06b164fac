// sds_io_sample OUT_DIR [CELLS]: writes a small run directory with every io writer (frames as
// .vtu/.svg/.png, series.pvd, stats.csv, and one inline-base64 .vtu), for check_outputs.py and
// for looking at the pictures. Prints the time each writer took.
#include "io/series.h"
#include "io/stats_csv.h"
#include "io/text.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

using namespace sds::io;

namespace {

// A hexagonal lattice clipped to a disk of about `cells` cells, triangulated (all triangles
// counter-clockwise), with a wave of "Wnt" and a "tissue" ring.
Frame disk_frame(int cells, std::int64_t step, double time) {
  Frame f;
  const double R = std::sqrt(cells / (2 * std::sqrt(3.0) / M_PI * 1.5 * 1.0)) * 0.95 + 1;
  const int m = int(R) + 2;
  std::map<std::pair<int, int>, std::int32_t> index;
  for (int j = -m; j <= m; ++j)
    for (int i = -m; i <= m; ++i) {
      const double x = i + 0.5 * j, y = j * std::sqrt(3.0) / 2;
      if (x * x + y * y > R * R) continue;
      index[{i, j}] = std::int32_t(f.x.size());
      f.x.push_back(x * (1 + 0.1 * time));
      f.y.push_back(y);
      f.radius.push_back(0.5);
    }
  for (const auto& [ij, a] : index) {
    auto at = [&](int di, int dj) {
      auto it = index.find({ij.first + di, ij.second + dj});
      return it == index.end() ? -1 : it->second;
    };
    const std::int32_t b = at(1, 0), c = at(0, 1), d = at(-1, 1);
    if (b >= 0 && c >= 0) f.simplices.push_back({a, b, c, -1});
    if (c >= 0 && d >= 0) f.simplices.push_back({a, c, d, -1});
  }
  NamedArray wnt{"Wnt", {}}, act{"gene.wingless", {}};
  NamedIntArray tissue{"tissue", {}};
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const double r = std::hypot(f.x[i], f.y[i]);
    wnt.values.push_back(0.5 + 0.5 * std::cos(f.x[i] * 0.5 + time) * std::exp(-r / R));
    act.values.push_back(wnt.values.back() > 0.6 ? 1.0 : 0.0);
    tissue.values.push_back(r > 0.7 * R ? 1 : 0);
  }
  f.point_data = {wnt, act};
  f.int_point_data = {tissue};
  f.step = step;
  f.time = time;
  return f;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sds_io_sample OUT_DIR [CELLS]\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  const int cells = argc > 2 ? std::atoi(argv[2]) : 400;
  PictureOptions picture;
  picture.color_by = "Wnt";
  picture.title = "io sample";
  FrameSeries series(out, SeriesFormats{true, true, true}, picture);
  StatsCsv stats(out / "stats.csv", {"step", "time", "cells", "simplices", "total Wnt"});
  for (int k = 0; k < 3; ++k) {
    const Frame f = disk_frame(cells, 10 * k, 0.5 * k);
    const auto t0 = std::chrono::steady_clock::now();
    if (Result r = series.write(f); !r) {
      std::fprintf(stderr, "sds_io_sample: %s\n", r.message().c_str());
      return 3;
    }
    double total = 0;
    for (double v : f.point_data[0].values) total += v;
    if (Result r = stats.append({double(f.step), f.time, double(f.cell_count()), double(f.simplices.size()), total}); !r) {
      std::fprintf(stderr, "sds_io_sample: %s\n", r.message().c_str());
      return 3;
    }
    std::printf("step %lld: %zu cells, %zu triangles: frame (vtu+svg+png+pvd) %.1f ms\n",
                static_cast<long long>(f.step), f.cell_count(), f.simplices.size(), ms_since(t0));
  }
  const Frame last = disk_frame(cells, 20, 1.0);
  if (Result r = write_vtu(last, out / "frames" / (step_name(20) + ".b64.vtu"), VtuOptions{VtuEncoding::inline_base64}); !r) {
    std::fprintf(stderr, "sds_io_sample: %s\n", r.message().c_str());
    return 3;
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (Result r = write_vtu(last, out / "timing.vtu"); !r) return 3;
  const double vtu_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  if (Result r = write_svg(last, out / "timing.svg", picture); !r) return 3;
  const double svg_ms = ms_since(t1);
  const auto t2 = std::chrono::steady_clock::now();
  if (Result r = write_png(last, out / "timing.png", picture); !r) return 3;
  std::printf("%zu cells: vtu %.1f ms, svg %.1f ms, png %.1f ms\n", last.cell_count(), vtu_ms, svg_ms, ms_since(t2));
  return 0;
}
