// Full-step benchmark (issue 4): the 2D step of a genome at 10^3..10^6 cells,
// without divisions (segmentation) and with them (a growing genome), with the
// per-stage breakdown, bytes per cell, divisions per second and the machine's
// memory bandwidth (STREAM triad) measured in the same run. Prints a table and
// one JSON line. Not a test: nothing here asserts a time.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include "../step_common.h"
#include "driver/driver.h"
#include "embryo.h"
#include "jit/jit.h"
#include "lower/lower.h"
#include "mesh/embryo.h"
#include "run.h"
#include "sim/simulation.h"
#include "topology/topology2d.h"

using namespace sds;
using bench::Clock;
using bench::Prepared;
using bench::seconds_since;
using bench::cpu_seconds;

namespace {


double rss_bytes() {
  std::ifstream f("/proc/self/statm");
  double pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

double triad_gbps() {
  size_t n = 8u << 20;  // 3 x 64 MiB
  std::vector<double> a(n, 0), b(n, 1), c(n, 2);
  double best = 1e300;
  for (int rep = 0; rep < 5; ++rep) {
    auto t = Clock::now();
    for (size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    best = std::min(best, seconds_since(t));
  }
  volatile double sink = a[n / 2];
  (void)sink;
  return 24.0 * static_cast<double>(n) / best / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  double budget = argc > 1 ? std::atof(argv[1]) : 2.0;  // seconds per measurement
  int64_t max_cells = argc > 2 ? std::atoll(argv[2]) : 1000000;
  int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  int64_t min_cells = argc > 4 ? std::atoll(argv[4]) : 1000;
  std::string only = argc > 5 ? argv[5] : "";  // run only the cases whose name contains this
  std::string root = SDS_SOURCE_DIR;
  struct Case { const char* name; std::string path; };
  std::vector<Case> cases = {{"segmentation (no divisions)", root + "/examples/segmentation.genome"},
                             {"growth (divisions)", root + "/tests/e2e/run/grow.genome"}};
  std::string err;
  auto jit = Jit::create(2, &err);
  if (!jit) {
    std::fprintf(stderr, "JIT: %s\n", err.c_str());
    return 1;
  }
  double bw = triad_gbps();
  std::printf("memory bandwidth (STREAM triad): %.1f GB/s\n", bw);
  std::printf("threads: %d; cpu ns: the process's CPU time per cell-step (with one thread, robust against other load); diff: the diffusion solver's memory traffic (bytes counted per pass, see diffusion.h) "
              "per second, and as a fraction of the triad bandwidth; it/solve: CG iterations per protein solve; carry: the "
              "fraction of steps whose physics started from the forces the last one ended with (nothing changed between)\n",
              threads);
  std::printf("%-28s %9s %7s %12s %9s %9s %9s %8s %8s %8s %8s %8s %8s %8s %7s %7s %7s %6s\n", "genome", "cells", "steps",
              "cell-steps/s", "ns/cell", "cpu ns", "B/cell", "kernel%", "protein%", "growth%", "action%", "physic%", "mesh%",
              "diffGB/s", "of bw", "it/solve", "substep", "carry");
  std::string json = "{\"bench\":\"step\",\"threads\":" + std::to_string(threads) +
                     ",\"bandwidth_gbps\":" + std::to_string(bw) + ",\"results\":[";
  std::vector<std::pair<int64_t, double>> seg_cost;
  int failures = 0;  // segmentation: cells, ns per cell-step
  bool first = true;
  for (const Case& c : cases) {
    if (!only.empty() && std::string(c.name).find(only) == std::string::npos) continue;
    Prepared p = bench::prepare(c.path, "bench");
    auto ck = jit->compile(p.kernel, &err);
    for (int64_t n = min_cells; n <= max_cells; n *= 10) {
      model::Model m = p.model;
      m.shape.kind = model::ShapeKind::Disk;
      m.shape.cells = n;
      m.shape.a = 0.5 * std::sqrt(static_cast<double>(n));  // spacing about 1
      m.world.max_cells = std::max<int64_t>(m.world.max_cells, 100 * n);  // the genome's cap is for its own embryo
      double rss0 = rss_bytes();
      auto org = make_embryo(m, p.params, &err);
      if (!org) {
        std::fprintf(stderr, "%s at %lld cells: cannot build the embryo: %s\n", c.name, static_cast<long long>(n), err.c_str());
        return 1;
      }
      GenomeSpec spec;
      fill_genome_spec(m, p.params, p.kernel, spec);
      SdsKernelFn fn = ck->fn;
      spec.kernel = [fn](const SdsCells* a, const SdsGlobals* g, const SdsOutputs* o, int64_t b, int64_t e) { fn(a, g, o, b, e); };
      spec.max_cells = 100 * n;
      Simulation sim(spec, std::move(*org), threads);
      const Simulation& view = sim;  // const reads: no connectivity rebuild
      int64_t cells0 = static_cast<int64_t>(view.organism().complex.cell_count());
      if (!sim.step()) { std::fprintf(stderr, "step failed: %s\n", sim.error().message.c_str()); return 1; }
      double bytes_per_cell = (rss_bytes() - rss0) / static_cast<double>(cells0);
      StageTimes before = sim.times();
      Simulation::DiffusionStats diff0 = sim.diffusion_stats();
      const int64_t substeps0 = sim.physics_substeps(), carried0 = sim.physics_carried();
      int64_t steps = 0, cell_steps = 0;
      auto t0 = Clock::now();
      const double cpu0 = cpu_seconds();
      while (seconds_since(t0) < budget || steps < 2) {
        cell_steps += static_cast<int64_t>(view.organism().complex.cell_count());
        if (!sim.step()) {  // reported, and the measurement covers the steps done
          std::printf("  (%s: the run stopped at step %lld: %s)\n", c.name, static_cast<long long>(sim.steps_done()),
                      sim.error().message.c_str());
          failures += 1;
          break;
        }
        ++steps;
      }
      if (steps == 0) continue;
      double total = seconds_since(t0);
      // CPU time of the process per cell-step: robust against other load on the machine with
      // one thread (with more it also counts the workers' short spin between sections).
      const double cpu_ns = 1e9 * (cpu_seconds() - cpu0) / static_cast<double>(cell_steps);
      double stage[StageTimes::kStages], sum = 0;
      for (int s = 0; s < StageTimes::kStages; ++s) {
        stage[s] = sim.times().seconds[static_cast<size_t>(s)] - before.seconds[static_cast<size_t>(s)];
        sum += stage[s];
      }
      double rate = static_cast<double>(cell_steps) / total;
      double ns_per_cell = 1e9 / rate;
      const Simulation::DiffusionStats& diff1 = sim.diffusion_stats();
      double diff_s = diff1.seconds - diff0.seconds, diff_bytes = diff1.bytes - diff0.bytes;
      double diff_gbps = diff_s > 0 ? diff_bytes / diff_s / 1e9 : 0;
      int64_t solves = diff1.solves - diff0.solves;
      double it_per_solve = solves ? static_cast<double>(diff1.iterations - diff0.iterations) / static_cast<double>(solves) : 0;
      if (c.path.find("segmentation") != std::string::npos) seg_cost.push_back({cells0, ns_per_cell});
      const double substeps = static_cast<double>(sim.physics_substeps() - substeps0) / static_cast<double>(steps);
      const double carried = static_cast<double>(sim.physics_carried() - carried0) / static_cast<double>(steps);
      std::printf("%-28s %9lld %7lld %12.4g %9.1f %9.1f %9.0f %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %8.2f %6.0f%% %7.1f %7.1f %5.0f%%\n",
                  c.name, static_cast<long long>(cells0), static_cast<long long>(steps), rate, ns_per_cell,
                  cpu_ns, bytes_per_cell, 100 * stage[0] / sum, 100 * stage[1] / sum, 100 * stage[2] / sum,
                  100 * stage[3] / sum, 100 * stage[4] / sum, 100 * stage[5] / sum, diff_gbps, 100 * diff_gbps / bw,
                  it_per_solve, substeps, 100 * carried);
      std::fflush(stdout);
      char buf[900];
      std::snprintf(buf, sizeof buf,
                    "%s{\"genome\":\"%s\",\"cells\":%lld,\"final_cells\":%zu,\"steps\":%lld,\"cell_steps_per_s\":%.6g,"
                    "\"ns_per_cell_step\":%.4g,\"cpu_ns_per_cell_step\":%.4g,\"bytes_per_cell\":%.0f,\"stage_seconds\":{\"kernel\":%.4g,\"proteins\":%.4g,"
                    "\"growth\":%.4g,\"actions\":%.4g,\"physics\":%.4g,\"mesh\":%.4g},\"diffusion\":{\"solve_seconds\":%.4g,"
                    "\"update_seconds\":%.4g,\"bytes\":%.6g,\"gbps\":%.4g,\"fraction_of_bandwidth\":%.4g,"
                    "\"iterations_per_solve\":%.3g},\"physics_substeps_per_step\":%.3g,\"physics_carried\":%.3g}",
                    first ? "" : ",", c.name, static_cast<long long>(cells0), view.organism().complex.cell_count(),
                    static_cast<long long>(steps), rate, ns_per_cell, cpu_ns, bytes_per_cell, stage[0], stage[1], stage[2],
                    stage[3], stage[4], stage[5], diff_s, diff1.update_seconds - diff0.update_seconds, diff_bytes,
                    diff_gbps, diff_gbps / bw, it_per_solve, substeps, carried);
      json += buf;
      first = false;
    }
  }
  // Scaling: per-cell cost at the largest size against 10^4 cells (segmentation).
  double ratio = 0;
  for (const auto& [cells, ns] : seg_cost)
    if (cells >= 5000 && cells < 50000)
      for (const auto& [big, big_ns] : seg_cost)
        if (big == seg_cost.back().first && big > cells) ratio = big_ns / ns;
  if (ratio > 0)
    std::printf("per-cell cost at %lld cells / at ~10^4 cells (segmentation): %.2f\n",
                static_cast<long long>(seg_cost.back().first), ratio);
  json += "],\"scaling_ratio\":" + std::to_string(ratio) + ",\"failed_runs\":" + std::to_string(failures);
  // Divisions per second: internal divisions in random directions on a 10^5-cell disk.
  {
    Complex k = mesh::disk_embryo(182, 1.0, 0.0, 1);
    std::mt19937_64 rng(5);
    std::vector<CellIndex> cells = k.cells();
    std::shuffle(cells.begin(), cells.end(), rng);
    std::uniform_real_distribution<double> u(0, 2 * M_PI);
    int done = 0, tried = 0;
    auto t = Clock::now();
    for (CellIndex c : cells) {
      if (tried == 20000) break;
      if (k.on_boundary(c)) continue;
      ++tried;
      double a = u(rng);
      done += topo2d::divide(k, c, Eigen::Vector2d(std::cos(a), std::sin(a))).ok;
    }
    double s = seconds_since(t);
    std::printf("divisions: %d of %d in %.3f s = %.4g divisions/s (on a %zu-cell disk)\n", done, tried, s, done / s,
                k.cell_count());
    json += ",\"divisions_per_s\":" + std::to_string(done / s) + "}";
  }
  std::printf("%s\n", json.c_str());
  return failures ? 3 : 0;
}
