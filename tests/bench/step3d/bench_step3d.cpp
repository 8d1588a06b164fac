// Full 3D step benchmark (issue 5): the step of a 3D genome on a TetGen sphere at 10^3..10^5
// (10^6 if asked) cells, without divisions (steady3d.genome) and with them (the e2e growth
// genome), with the per-stage breakdown, physics sub-steps and diffusion iterations. Prints a
// table and one JSON line. Not a test: nothing here asserts a time.
// usage: sds_bench_step3d [SECONDS_PER_MEASUREMENT] [MAX_CELLS] [THREADS] [MIN_CELLS] [CASE] [ROUNDS]
// CASE: run only the genomes whose name starts with it (steady3d, grow3d); ROUNDS (default 1):
// steady3d's sizes measured in that many interleaved rounds, reported as the median round.
#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../step_rounds.h"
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

namespace {

// What one measurement of one organism gives: the common figures and the connectivity rebuilds.
struct Measurement : bench::Common {
  double rebuilds = 0;  // per step
};

// One measurement of organism s: its steps for `budget` seconds and what they cost.
Measurement measure(bench::Sized& s, double budget, const char* name, int& failures) {
  Measurement m;
  const Simulation& sim = *s.sim;
  const bench::Snapshot before = bench::snapshot(sim);
  const int64_t rebuilds0 = sim.connectivity_rebuilds();
  bench::fill(m, sim, before, bench::step_for(s, budget, name, failures));
  if (m.steps > 0)
    m.rebuilds = static_cast<double>(sim.connectivity_rebuilds() - rebuilds0) / static_cast<double>(m.steps);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 3.0;
  const int64_t max_cells = argc > 2 ? std::atoll(argv[2]) : 100000;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  const int64_t min_cells = argc > 4 ? std::atoll(argv[4]) : 1000;
  const std::string only = argc > 5 ? argv[5] : "";
  const int rounds = std::max(1, argc > 6 ? std::atoi(argv[6]) : 1);
  const std::string root = SDS_SOURCE_DIR;
  // steady3d is measured in `rounds` interleaved rounds (every size once per round, the order
  // reversed every other round; each row the median round), so the host's slow and quiet phases
  // fall on every size alike; grow3d once per size (it grows while measured).
  struct Case {
    const char* name;
    std::string path;
    int rounds;
  };
  const std::vector<Case> cases = {{"steady3d (no divisions)", root + "/tests/bench/step3d/steady3d.genome", rounds},
                                   {"grow3d (divisions)", root + "/tests/e2e/run_3d/grow3d.genome", 1}};
  std::string err;
  auto jit = Jit::create(2, &err);
  if (!jit) {
    std::fprintf(stderr, "JIT: %s\n", err.c_str());
    return 1;
  }
  std::printf("threads: %d; rounds: %d (steady3d; each row is the round of median cell-steps/s, `range` the slowest "
              "and fastest); embryo: TetGen sphere, spacing ~1; times exclude the first step\n",
              threads, rounds);
  std::printf("%-24s %8s %8s %6s %12s %19s %9s %9s %8s %8s %8s %8s %8s %8s %8s %8s %8s\n", "genome", "cells", "final",
              "steps", "cell-steps/s", "range", "ns/cell", "cpu ns", "kernel%", "protein%", "growth%", "action%",
              "physic%", "mesh%", "it/solve", "substep", "rebuilds");
  std::string json = "{\"bench\":\"step3d\",\"threads\":" + std::to_string(threads) + ",\"rounds\":" +
                     std::to_string(rounds) + ",\"results\":[";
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
    std::vector<bench::Sized> sizes;
    std::vector<double> embryo_s;  // per size: seconds to build its embryo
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
      bench::Sized s;
      const double built = seconds_since(te);
      GenomeSpec spec;
      fill_genome_spec(m, p.params, p.kernel, spec);
      SdsKernelFn fn = ck->fn;
      spec.kernel = [fn](const SdsCells* a, const SdsGlobals* g, const SdsOutputs* o, int64_t b, int64_t e) {
        fn(a, g, o, b, e);
      };
      spec.max_cells = 100 * n;
      s.sim = std::make_unique<Simulation>(spec, std::move(*org), threads);
      s.cells = static_cast<int64_t>(static_cast<const Simulation&>(*s.sim).organism().complex.cell_count());
      if (!s.sim->step()) {
        std::printf("  (%s at %lld cells: the first step failed: %s)\n", c.name, static_cast<long long>(s.cells),
                    s.sim->error().message.c_str());
        ++failures;
        continue;
      }
      sizes.push_back(std::move(s));
      embryo_s.push_back(built);
    }
    std::vector<std::vector<Measurement>> got(sizes.size());
    for (int r = 0; r < c.rounds; ++r)
      for (size_t k = 0; k < sizes.size(); ++k) {
        const size_t i = r % 2 ? sizes.size() - 1 - k : k;
        if (sizes[i].stopped) continue;
        Measurement m = measure(sizes[i], budget, c.name, failures);
        if (m.steps > 0) got[i].push_back(m);
      }
    for (size_t i = 0; i < sizes.size(); ++i) {
      if (got[i].empty()) continue;
      std::string range;
      const Measurement m = bench::median_round(got[i], range);
      const double sum = m.stage_total();
      std::printf("%-24s %8lld %8zu %6lld %12.4g %19s %9.0f %9.0f %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %8.1f %8.1f %8.2f\n",
                  c.name, static_cast<long long>(sizes[i].cells), m.final_cells, static_cast<long long>(m.steps), m.rate,
                  range.c_str(), 1e9 / m.rate, m.cpu_ns, 100 * m.stage[0] / sum, 100 * m.stage[1] / sum, 100 * m.stage[2] / sum,
                  100 * m.stage[3] / sum, 100 * m.stage[4] / sum, 100 * m.stage[5] / sum, m.it_per_solve, m.substeps, m.rebuilds);
      std::fflush(stdout);
      std::string rates;
      for (const Measurement& g : got[i]) {
        if (!rates.empty()) rates += ',';
        rates += std::to_string(g.rate);
      }
      char buf[900];
      std::snprintf(buf, sizeof buf,
                    "%s{\"genome\":\"%s\",\"cells\":%lld,\"final_cells\":%zu,\"steps\":%lld,\"cell_steps_per_s\":%.6g,"
                    "\"rounds_cell_steps_per_s\":[%s],"
                    "\"ns_per_cell_step\":%.4g,\"cpu_ns_per_cell_step\":%.4g,\"embryo_seconds\":%.3g,\"stage_seconds\":{\"kernel\":%.4g,"
                    "\"proteins\":%.4g,\"growth\":%.4g,\"actions\":%.4g,\"physics\":%.4g,\"mesh\":%.4g},"
                    "\"diffusion_iterations_per_solve\":%.3g,\"physics_substeps_per_step\":%.3g,\"rebuilds_per_step\":%.3g}",
                    first ? "" : ",", c.name, static_cast<long long>(sizes[i].cells), m.final_cells,
                    static_cast<long long>(m.steps), m.rate, rates.c_str(), 1e9 / m.rate, m.cpu_ns, embryo_s[i],
                    m.stage[0], m.stage[1], m.stage[2], m.stage[3], m.stage[4], m.stage[5], m.it_per_solve, m.substeps, m.rebuilds);
      json += buf;
      first = false;
    }
  }
  json += "],\"failed_runs\":" + std::to_string(failures) + "}";
  std::printf("%s\n", json.c_str());
  return failures ? 3 : 0;
}
