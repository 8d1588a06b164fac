// Full 3D step benchmark (issue 5): the step of a 3D genome on a TetGen sphere at 10^3..10^5
// (10^6 if asked) cells, without divisions (steady3d.genome) and with them (the e2e growth
// genome), with the per-stage breakdown, physics sub-steps and diffusion iterations. Prints a
// table and one JSON line. Not a test: nothing here asserts a time.
// usage: sds_bench_step3d [SECONDS_PER_MEASUREMENT] [MAX_CELLS] [THREADS] [MIN_CELLS] [CASE]
// CASE: run only the genomes whose name starts with it (steady3d, grow3d).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../step_common.h"
#include "driver/driver.h"
#include "embryo.h"
#include "jit/jit.h"
#include "lower/lower.h"
#include "run.h"
#include "sim/simulation.h"

using namespace sds;
using bench::Clock;
using bench::Prepared;
using bench::seconds_since;

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 3.0;
  const int64_t max_cells = argc > 2 ? std::atoll(argv[2]) : 100000;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  const int64_t min_cells = argc > 4 ? std::atoll(argv[4]) : 1000;
  const std::string only = argc > 5 ? argv[5] : "";
  const std::string root = SDS_SOURCE_DIR;
  struct Case {
    const char* name;
    std::string path;
  };
  const std::vector<Case> cases = {{"steady3d (no divisions)", root + "/tests/bench/step3d/steady3d.genome"},
                                   {"grow3d (divisions)", root + "/tests/e2e/run_3d/grow3d.genome"}};
  std::string err;
  auto jit = Jit::create(2, &err);
  if (!jit) {
    std::fprintf(stderr, "JIT: %s\n", err.c_str());
    return 1;
  }
  std::printf("threads: %d; embryo: TetGen sphere, spacing ~1; times exclude the first step\n", threads);
  std::printf("%-24s %8s %8s %6s %12s %9s %9s %8s %8s %8s %8s %8s %8s %8s %8s %8s\n", "genome", "cells", "final", "steps",
              "cell-steps/s", "ns/cell", "cpu ns", "kernel%", "protein%", "growth%", "action%", "physic%", "mesh%", "it/solve",
              "substep", "rebuilds");
  std::string json = "{\"bench\":\"step3d\",\"threads\":" + std::to_string(threads) + ",\"results\":[";
  bool first = true;
  int failures = 0;
  for (const Case& c : cases) {
    if (std::string(c.name).rfind(only, 0) != 0) continue;
    const Prepared p = bench::prepare(c.path, "bench3d");
    auto ck = jit->compile(p.kernel, &err);
    if (!ck) {
      std::fprintf(stderr, "JIT: %s\n", err.c_str());
      return 1;
    }
    for (int64_t n = min_cells; n <= max_cells; n *= 10) {
      model::Model m = p.model;
      m.shape.kind = model::ShapeKind::Sphere;
      m.shape.cells = n;
      m.shape.a = std::cbrt(3.0 * static_cast<double>(n) / (4.0 * M_PI));  // spacing about 1
      m.world.max_cells = std::max<int64_t>(m.world.max_cells, 100 * n);  // the genome's cap is for its own embryo
      const auto te = Clock::now();
      auto org = make_embryo(m, p.params, &err);
      if (!org) {
        std::fprintf(stderr, "embryo: %s\n", err.c_str());
        return 1;
      }
      const double embryo_s = seconds_since(te);
      GenomeSpec spec;
      fill_genome_spec(m, p.params, p.kernel, spec);
      SdsKernelFn fn = ck->fn;
      spec.kernel = [fn](const SdsCells* a, const SdsGlobals* g, const SdsOutputs* o, int64_t b, int64_t e) {
        fn(a, g, o, b, e);
      };
      spec.max_cells = 100 * n;
      Simulation sim(spec, std::move(*org), threads);
      const Simulation& view = sim;
      const int64_t cells0 = static_cast<int64_t>(view.organism().complex.cell_count());
      if (!sim.step()) {
        std::printf("  (%s at %lld cells: the first step failed: %s)\n", c.name, static_cast<long long>(cells0),
                    sim.error().message.c_str());
        ++failures;
        continue;
      }
      const StageTimes before = sim.times();
      const Simulation::DiffusionStats diff0 = sim.diffusion_stats();
      const int64_t substeps0 = sim.physics_substeps(), rebuilds0 = sim.connectivity_rebuilds();
      int64_t steps = 0, cell_steps = 0;
      const auto t0 = Clock::now();
      const double cpu0 = bench::cpu_seconds();
      while (seconds_since(t0) < budget || steps < 2) {
        cell_steps += static_cast<int64_t>(view.organism().complex.cell_count());
        if (!sim.step()) {
          std::printf("  (%s: the run stopped at step %lld: %s)\n", c.name, static_cast<long long>(sim.steps_done()),
                      sim.error().message.c_str());
          ++failures;
          break;
        }
        ++steps;
      }
      if (steps == 0) continue;
      const double total = seconds_since(t0);
      const double cpu = bench::cpu_seconds() - cpu0;  // all threads: meaningful on a loaded machine
      double stage[StageTimes::kStages], sum = 0;
      for (int s = 0; s < StageTimes::kStages; ++s) {
        stage[s] = sim.times().seconds[static_cast<size_t>(s)] - before.seconds[static_cast<size_t>(s)];
        sum += stage[s];
      }
      const double rate = static_cast<double>(cell_steps) / total;
      const Simulation::DiffusionStats& diff1 = sim.diffusion_stats();
      const int64_t solves = diff1.solves - diff0.solves;
      const double it = solves ? static_cast<double>(diff1.iterations - diff0.iterations) / static_cast<double>(solves) : 0;
      const double substeps = static_cast<double>(sim.physics_substeps() - substeps0) / static_cast<double>(steps);
      const double rebuilds = static_cast<double>(sim.connectivity_rebuilds() - rebuilds0) / static_cast<double>(steps);
      const size_t final_cells = view.organism().complex.cell_count();
      std::printf("%-24s %8lld %8zu %6lld %12.4g %9.0f %9.0f %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %8.1f %8.1f %8.2f\n",
                  c.name, static_cast<long long>(cells0), final_cells, static_cast<long long>(steps), rate, 1e9 / rate,
                  1e9 * cpu / static_cast<double>(cell_steps), 100 * stage[0] / sum, 100 * stage[1] / sum, 100 * stage[2] / sum, 100 * stage[3] / sum,
                  100 * stage[4] / sum, 100 * stage[5] / sum, it, substeps, rebuilds);
      std::fflush(stdout);
      char buf[800];
      std::snprintf(buf, sizeof buf,
                    "%s{\"genome\":\"%s\",\"cells\":%lld,\"final_cells\":%zu,\"steps\":%lld,\"cell_steps_per_s\":%.6g,"
                    "\"ns_per_cell_step\":%.4g,\"cpu_ns_per_cell_step\":%.4g,\"embryo_seconds\":%.3g,\"stage_seconds\":{\"kernel\":%.4g,"
                    "\"proteins\":%.4g,\"growth\":%.4g,\"actions\":%.4g,\"physics\":%.4g,\"mesh\":%.4g},"
                    "\"diffusion_iterations_per_solve\":%.3g,\"physics_substeps_per_step\":%.3g,\"rebuilds_per_step\":%.3g}",
                    first ? "" : ",", c.name, static_cast<long long>(cells0), final_cells, static_cast<long long>(steps),
                    rate, 1e9 / rate, 1e9 * cpu / static_cast<double>(cell_steps), embryo_s, stage[0], stage[1], stage[2], stage[3], stage[4], stage[5], it, substeps, rebuilds);
      json += buf;
      first = false;
    }
  }
  json += "],\"failed_runs\":" + std::to_string(failures) + "}";
  std::printf("%s\n", json.c_str());
  return failures ? 3 : 0;
}
