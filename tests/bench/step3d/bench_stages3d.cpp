// Per-pass timings of the 3D step's connectivity and geometry passes on a TetGen sphere (not a
// test; issue 5): Adjacency3::build, the in-place diffusion operator update, Physics<3>::step
// (CPU time per cell per sub-step, and the spread of the per-cell stiffness bounds that choose the
// sub-step), collision detection, the inverted-tetrahedron scan and improve_quality, each
// repeated and reported as the median wall time and the process CPU time per call, with 1 thread
// and with THREADS.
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
#include "physics/physics.h"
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

// Physics<3>::step over one step of the bench genome's dt with the default spring, volume and
// damping and mass = 4/3 π r³ (as the simulation gives it), from rest on the embryo: CPU time per
// sub-step per cell and the sub-step count; and the spread of the per-cell stiffness bounds
// R_i / m_i that choose the sub-step (the largest sets it).
void measure_physics(const Complex& k, const Adjacency& a, const Adjacency3& a3, ChunkRunner* runner, int repeats) {
  const std::size_t n = a.cells();
  std::vector<double> x(n), y(n), z(n), vx(n), vy(n), vz(n), m(n), r(n);
  auto reset = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      const double* p = k.position_data(a.live[i]);
      x[i] = p[0], y[i] = p[1], z[i] = p[2];
      vx[i] = vy[i] = vz[i] = 0;
      r[i] = k.radius(a.live[i]);
      m[i] = 4.0 / 3.0 * M_PI * r[i] * r[i] * r[i];
    }
  };
  physics::Physics<3> phys;
  phys.runner = runner;
  physics::Params params;
  params.kd = 10;
  params.kv = 5;
  params.damping = 0.5;
  physics::Bodies<3> bodies{{x, y, z}, {vx, vy, vz}, m, r, {}};
  physics::Connectivity<3> conn{a.edges, a3.tets, a.row_start, a.cell_edges, a3.tet_start, a3.cell_tets};
  conn.edge_others = a.neighbour;  // as the step gives them
  int substeps = 0;
  std::vector<double> cpu;
  for (int rep = 0; rep <= repeats; ++rep) {
    reset();
    phys.forget();  // from rest: no closing half kick pending from the last repeat
    const double c0 = cpu_now();
    const physics::StepReport report = phys.step(bodies, conn, params, 0.02);
    if (rep > 0) cpu.push_back(cpu_now() - c0);  // the first call sizes the scratch arrays
    substeps = report.substeps;
  }
  std::sort(cpu.begin(), cpu.end());
  const double median = cpu[cpu.size() / 2];
  std::printf("  %-28s %9.2f ms CPU (median), %d sub-steps, %.1f ns CPU per cell per sub-step\n",
              "Physics<3>::step (dt 0.02)", 1e3 * median, substeps,
              1e9 * median / (static_cast<double>(substeps) * static_cast<double>(n)));
  reset();
  std::vector<double> rows, blocks;
  const double bound = physics::Physics<3>::stiffness_bound(bodies, conn, params, &rows, &blocks);
  for (std::size_t i = 0; i < n; ++i) rows[i] /= m[i];
  std::vector<double> sorted = rows;
  std::sort(sorted.begin(), sorted.end());
  const auto q = [&](double f) { return sorted[std::min(n - 1, static_cast<std::size_t>(f * static_cast<double>(n)))]; };
  std::printf("    stiffness bound R_i/m_i: median %.4g, 99%% %.4g, 99.9%% %.4g, max %.4g\n", q(0.5), q(0.99), q(0.999),
              sorted.back());
  std::vector<double> radii = r;
  std::sort(radii.begin(), radii.end());
  const std::size_t worst = static_cast<std::size_t>(std::max_element(rows.begin(), rows.end()) - rows.begin());
  std::printf("    the stiffest cell: radius %.3g (median %.3g, min %.3g), %d edges, %d tetrahedra, R_i %.4g%s\n", r[worst],
              radii[n / 2], radii[0], a.row_start[worst + 1] - a.row_start[worst], a3.tet_start[worst + 1] - a3.tet_start[worst],
              rows[worst] * m[worst], a.on_boundary[worst] ? ", on the boundary" : "");
  std::sort(blocks.begin(), blocks.end());
  std::printf("    block Gershgorin rows B_i: median %.4g, 99%% %.4g, max %.4g; the bound taken %.4g\n", blocks[n / 2],
              blocks[99 * n / 100], blocks.back(), bound);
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
            [&] { diffusion::update_operator_3d(x, y, z, a3.tets, a3.tet_start, a3.cell_tets, op, scratch, runner, a3.tet_offsets); });
    measure_physics(k, a, a3, runner, repeats);
    collision::Detector3 detector;
    detector.runner = runner;
    collision::Mesh3 mesh{x, y, z, a3.tets};
    mesh.nbr_offset = a.row_start;
    mesh.nbr_list = a.neighbour;
    measure("Detector3::detect", repeats, [&] { detector.detect(mesh); });
    std::printf("    (%zu contacts, %zu point tests)\n", detector.contacts().size(), detector.stats().candidate_tests);
    collision::Mesh3 boundary_mesh = mesh;
    boundary_mesh.tested = a.on_boundary;
    measure("Detector3::detect (boundary)", repeats, [&] { detector.detect(boundary_mesh); });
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
