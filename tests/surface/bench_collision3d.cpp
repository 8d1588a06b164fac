// Benchmark of 3D collision detection (Teschner spatial hashing of cells against
// tetrahedra; target < 5 ms for 20,000 tetrahedra): a jittered box with no contacts (every cell, or only
// the boundary cells tested), a 162,000-tetrahedron box, and two boxes pushed into each other
// (detection + Heidelberger depths). Best and median of N runs;
// a table and one JSON line. Usage: sds_bench_collision3d [RUNS]
#include "collision/collision3d.h"
#include "surface/surface.h"
#include "tet_meshes.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

namespace {

using namespace sds;

struct Row {
  std::string name;
  std::size_t tets, cells, tests, contacts;
  double best_ms, median_ms, best_cpu_ms;
};

double thread_cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

// Boundary flags: the corners of faces in exactly one tetrahedron.
std::vector<std::uint8_t> boundary_of(const test::TetBody& b) {
  std::vector<surface::BoundaryFace> faces;
  surface::SortScratch<4> scratch;
  std::string error;
  std::vector<std::uint8_t> flags(b.size(), 0);
  if (surface::boundary_faces(b.tets, faces, scratch, error))
    for (const auto& f : faces)
      for (std::int32_t c : f.corners) flags[c] = 1;
  return flags;
}

Row measure(const std::string& name, const test::TetBody& b, int runs, bool depths, bool boundary_only = false) {
  collision::Detector3 detector;
  const std::vector<std::uint8_t> boundary = boundary_only ? boundary_of(b) : std::vector<std::uint8_t>{};
  const collision::Mesh3 mesh{b.x, b.y, b.z, b.tets, boundary};
  std::vector<double> ms, cpu;
  std::size_t contacts = 0;
  for (int r = 0; r < runs + 2; ++r) {  // two warm-up runs
    const double c0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    if (depths) contacts = detector.detect(mesh).size();
    else contacts = detector.find_penetrations(mesh).size() - std::count(detector.penetrated().begin(), detector.penetrated().end(), -1);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_ms();
    if (r >= 2) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count()), cpu.push_back(c1 - c0);
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  return {name,     b.tets.size(), b.size(), detector.stats().candidate_tests, contacts, ms.front(), ms[ms.size() / 2],
          cpu.front()};
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 30;
  std::vector<Row> rows;
  // 15³ cubes × 6 = 20,250 tetrahedra, interior cells jittered by up to 0.2 edge.
  const test::TetBody box = test::box_body(15, 15, 15, 1.0, 0.2, 1);
  rows.push_back(measure("box, no contact", box, runs, false));
  rows.push_back(measure("box, detect()", box, runs, true));
  rows.push_back(measure("box, boundary cells only", box, runs, false, true));
  // 30³ cubes: 162,000 tetrahedra, 29,791 cells (5,402 on the boundary).
  const test::TetBody big = test::box_body(30, 30, 30, 1.0, 0.2, 4);
  rows.push_back(measure("big box, no contact", big, std::max(1, runs / 4), false));
  rows.push_back(measure("big box, boundary cells only", big, std::max(1, runs / 4), false, true));
  // Two 12×12×12-cube boxes (10,368 tetrahedra each) overlapping by two layers.
  test::TetBody two = test::box_body(12, 12, 12, 1.0, 0.2, 2);
  const test::TetBody other = test::box_body(12, 12, 12, 1.0, 0.2, 3);
  const std::int32_t base = static_cast<std::int32_t>(two.size());
  for (std::size_t v = 0; v < other.size(); ++v) {
    two.x.push_back(other.x[v] + 10.1), two.y.push_back(other.y[v] + 0.3), two.z.push_back(other.z[v] + 0.2);
  }
  for (auto t : other.tets) two.tets.push_back({t[0] + base, t[1] + base, t[2] + base, t[3] + base});
  rows.push_back(measure("two boxes overlapping, detect()", two, runs, true));

  std::printf("%-34s %8s %7s %9s %9s %9s %10s %12s\n", "case", "tets", "cells", "tests", "contacts", "best ms",
              "median ms", "best cpu ms");
  for (const Row& r : rows)
    std::printf("%-34s %8zu %7zu %9zu %9zu %9.3f %10.3f %12.3f\n", r.name.c_str(), r.tets, r.cells, r.tests, r.contacts,
                r.best_ms, r.median_ms, r.best_cpu_ms);
  std::printf("{\"benchmark\": \"collision3d\", \"runs\": %d, \"cases\": [", runs);
  for (std::size_t i = 0; i < rows.size(); ++i)
    std::printf("%s{\"case\": \"%s\", \"tets\": %zu, \"cells\": %zu, \"contacts\": %zu, \"best_ms\": %.4f, "
                "\"median_ms\": %.4f, \"best_cpu_ms\": %.4f}",
                i ? ", " : "", rows[i].name.c_str(), rows[i].tets, rows[i].cells, rows[i].contacts, rows[i].best_ms,
                rows[i].median_ms, rows[i].best_cpu_ms);
  std::printf("], \"target_ms\": 5}\n");
  return 0;
}
