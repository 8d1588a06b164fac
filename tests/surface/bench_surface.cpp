// Benchmark of the per-frame 3D surface outputs: SurfaceBuilder (boundary faces + Loop
// subdivision) at 0..3 levels, and writing PLY (binary), OBJ and the PNG preview, on balls of
// ~10^3..10^5 cells. Best of N runs; a table and one JSON line. Not a test.
// Usage: sds_bench_surface [RUNS] [OUT_DIR]
#include "io/obj.h"
#include "io/ply.h"
#include "io/surface_picture.h"
#include "surface/output.h"
#include "tet_meshes.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace {

using namespace sds;

double best_ms(int runs, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < runs + 1; ++r) {  // one warm-up
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    if (r > 0) best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return best;
}

struct Row {
  std::size_t cells, tets, levels, vertices, triangles;
  double build_ms, ply_ms, obj_ms, png_ms;
};

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const std::filesystem::path out = argc > 2 ? argv[2] : std::filesystem::temp_directory_path() / "sds-bench-surface";
  std::filesystem::create_directories(out);
  std::vector<Row> rows;
  for (int n : {10, 22, 46}) {  // (n+1)³ cells: 1,331 / 12,167 / 103,823
    const test::TetBody ball = test::ball_body(n, n / 2.0);
    std::vector<double> scalar(ball.z);
    const surface::TetMesh mesh{ball.x, ball.y, ball.z, ball.tets, ball.radius, scalar};
    for (int levels : {0, 1, 2, 3}) {
      if (n == 46 && levels == 3) continue;  // 2.6 M triangles: beyond what a frame wants
      surface::SurfaceBuilder builder;
      surface::Options options;
      options.levels = levels;
      Row row{ball.size(), ball.tets.size(), static_cast<std::size_t>(levels), 0, 0, 0, 0, 0, 0};
      row.build_ms = best_ms(runs, [&] {
        if (!builder.build(mesh, options)) std::fprintf(stderr, "%s\n", builder.error().c_str()), std::exit(1);
      });
      row.vertices = builder.surface().vertex_count();
      row.triangles = builder.surface().triangles.size();
      io::SurfaceFrame frame;
      surface::to_frame(builder.surface(), 0, 0, "z", frame);
      auto check = [](const io::Result& r) {
        if (!r) std::fprintf(stderr, "%s\n", r.message().c_str()), std::exit(1);
      };
      row.ply_ms = best_ms(runs, [&] { check(io::write_ply(frame, out / "s.ply")); });
      row.obj_ms = best_ms(runs, [&] { check(io::write_obj(frame, out / "s.obj")); });
      row.png_ms = best_ms(runs, [&] { check(io::write_surface_png(frame, out / "s.png")); });
      rows.push_back(row);
    }
  }
  std::printf("%8s %8s %6s %9s %10s %9s %8s %8s %8s\n", "cells", "tets", "levels", "vertices", "triangles",
              "build ms", "ply ms", "obj ms", "png ms");
  for (const Row& r : rows)
    std::printf("%8zu %8zu %6zu %9zu %10zu %9.2f %8.2f %8.2f %8.2f\n", r.cells, r.tets, r.levels, r.vertices,
                r.triangles, r.build_ms, r.ply_ms, r.obj_ms, r.png_ms);
  std::printf("{\"benchmark\": \"surface\", \"runs\": %d, \"rows\": [", runs);
  for (std::size_t i = 0; i < rows.size(); ++i)
    std::printf("%s{\"cells\": %zu, \"tets\": %zu, \"levels\": %zu, \"triangles\": %zu, \"build_ms\": %.3f, "
                "\"ply_ms\": %.3f, \"obj_ms\": %.3f, \"png_ms\": %.3f}",
                i ? ", " : "", rows[i].cells, rows[i].tets, rows[i].levels, rows[i].triangles, rows[i].build_ms,
                rows[i].ply_ms, rows[i].obj_ms, rows[i].png_ms);
  std::printf("]}\n");
  std::error_code ec;
  std::filesystem::remove_all(out, ec);
  return 0;
}
