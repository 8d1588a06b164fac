// Per-pass timings of the 3D step's connectivity and geometry passes on a TetGen sphere (not a
// test; issue 5): Adjacency3::build, the in-place diffusion operator update, collision
// detection, the inverted-tetrahedron scan and improve_quality, each repeated and reported as
// the median wall time and the process CPU time per call, with 1 thread and with THREADS.
// usage: sds_bench_stages3d [CELLS] [REPEATS] [THREADS]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <vector>

#include "collision/collision3d.h"
#include "diffusion/diffusion.h"
#include "sim/adjacency3d.h"
#include "sim/thread_pool.h"
#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

using namespace sds;

namespace {

double cpu_now() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void measure(const char* name, int repeats, const std::function<void()>& body) {
  std::vector<double> wall;
  double cpu = 0;
  body();  // warm
  for (int r = 0; r < repeats; ++r) {
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    body();
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu += cpu_now() - c0;
  }
  std::sort(wall.begin(), wall.end());
  std::printf("  %-28s %9.2f ms wall (median) %9.2f ms CPU\n", name, 1e3 * wall[wall.size() / 2], 1e3 * cpu / repeats);
}

}  // namespace

int main(int argc, char** argv) {
  const int cells = argc > 1 ? std::atoi(argv[1]) : 100000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  Complex k = mesh3d::sphere(std::cbrt(3.0 * cells / (4.0 * M_PI)), cells);
  std::printf("TetGen sphere: %zu cells, %zu tetrahedra\n", k.cell_count(), k.simplex_count());
  for (int t : {1, threads}) {
    ThreadPool pool(t);
    ChunkRunner* runner = t > 1 ? &pool : nullptr;
    std::printf("threads %d\n", t);
    Adjacency a;
    Adjacency3 a3;
    measure("Adjacency3::build", repeats, [&] { a3.build(k, a, runner); });
    const std::size_t n = a.cells();
    std::vector<double> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double* p = k.position_data(a.live[i]);
      x[i] = p[0], y[i] = p[1], z[i] = p[2];
    }
    diffusion::Operator op;
    op.cells = static_cast<int>(n);
    op.row_start = a.row_start;
    op.neighbour = a.neighbour;
    diffusion::OperatorScratch3 scratch;
    measure("update_operator_3d", repeats,
            [&] { diffusion::update_operator_3d(x, y, z, a3.tets, a3.tet_start, a3.cell_tets, op, scratch, runner); });
    collision::Detector3 detector;
    detector.runner = runner;
    collision::Mesh3 mesh{x, y, z, a3.tets};
    mesh.nbr_offset = a.row_start;
    mesh.nbr_list = a.neighbour;
    measure("Detector3::detect", repeats, [&] { detector.detect(mesh); });
    std::printf("    (%zu contacts, %zu point tests)\n", detector.contacts().size(), detector.stats().candidate_tests);
    std::size_t inverted = 0;
    measure("inverted scan", repeats, [&] {
      inverted = 0;
      for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) inverted += k.simplex_alive(s) && !(k.signed_volume(s) > 0);
    });
    Complex copy = k;
    topo3d::QualityOptions quality;
    quality.runner = runner;
    quality.summary = false;  // as the step calls it
    measure("improve_quality (settled)", repeats, [&] { topo3d::improve_quality(copy, quality); });
  }
  return 0;
}
