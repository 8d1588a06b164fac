// The 3D embryos' make-up: for the built-in shapes at several counts, how many cells are on
// the surface, the surface and interior cells' mean radius, the smallest radius (the lightest
// cell sets the physics sub-step), the smallest dihedral angle, the largest valence and the
// build time. Prints a table and a JSON line. Usage: sds_bench_embryo3d [CELLS...]
// (default: the embryo test's shapes, the limb example's sphere and larger spheres).
#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace sds;

namespace {

struct Shape {
  std::string kind;
  double a, b, c;
  int cells;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<Shape> shapes = {{"sphere", 2, 2, 2, 500},      {"sphere", 2, 2, 2, 3000},
                               {"ellipsoid", 3, 1, 1.5, 800}, {"box", 2, 1, 3, 600},
                               {"sphere", 2.5, 2.5, 2.5, 300}, {"sphere", 5, 5, 5, 20000}};
  if (argc > 1) {
    shapes.clear();
    for (int i = 1; i < argc; ++i) {
      const int n = std::atoi(argv[i]);
      const double r = std::cbrt(3.0 * n / (4.0 * M_PI));  // spacing about 1, as the step benchmark's
      shapes.push_back({"sphere", r, r, r, n});
    }
  }
  std::printf("%-9s %6s %6s %7s %8s %8s %8s %9s %8s %7s\n", "shape", "asked", "cells", "surface", "r surf",
              "r inner", "r min", "min dihed", "valence", "build s");
  std::string json = "{\"bench\":\"embryo3d\",\"results\":[";
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const Shape& s = shapes[i];
    const auto t0 = std::chrono::steady_clock::now();
    const Complex k = s.kind == "box" ? mesh3d::box(s.a, s.b, s.c, s.cells) : mesh3d::ellipsoid(s.a, s.b, s.c, s.cells);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const topo3d::QualityStats q = topo3d::measure_quality(k);
    const mesh3d::CellSizes z = mesh3d::cell_sizes(k);
    const double fraction = double(z.surface) / double(k.cell_count());
    std::printf("%-9s %6d %6zu %6.0f%% %8.3f %8.3f %8.3f %9.1f %8d %7.2f\n", s.kind.c_str(), s.cells, k.cell_count(),
                100 * fraction, z.surface_radius, z.interior_radius, z.smallest_radius, q.min_dihedral_deg, q.max_valence, seconds);
    char row[512];
    std::snprintf(row, sizeof row,
                  "%s{\"shape\":\"%s\",\"asked\":%d,\"cells\":%zu,\"surface_fraction\":%.4f,\"radius_surface\":%.4f,"
                  "\"radius_interior\":%.4f,\"radius_min\":%.4f,\"min_dihedral_deg\":%.2f,\"max_valence\":%d,\"seconds\":%.3f}",
                  i ? "," : "", s.kind.c_str(), s.cells, k.cell_count(), fraction, z.surface_radius,
                  z.interior_radius, z.smallest_radius,
                  q.min_dihedral_deg, q.max_valence, seconds);
    json += row;
  }
  std::printf("%s]}\n", json.c_str());
  return 0;
}
