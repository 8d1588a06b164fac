// What the 2D and 3D step benchmarks share for measuring in rounds: the organism kept per size,
// the stepping loop that times it, the figures both report and the median round.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sim/simulation.h"
#include "step_common.h"

namespace sds::bench {

// One organism of one size, kept between the rounds of a measurement.
struct Sized {
  int64_t cells = 0;
  std::unique_ptr<Simulation> sim;
  bool stopped = false;  // its run failed; not measured again
};

// What step_for() did: steps, cell-steps (the cells at each step's start, summed), wall and
// process CPU seconds.
struct Stepped {
  int64_t steps = 0, cell_steps = 0;
  double seconds = 0, cpu_seconds = 0;
};

// Steps the organism for at least `budget` seconds and two steps. A failed step is reported and
// counted in `failures`, and stops this size (the measurement covers the steps done).
inline Stepped step_for(Sized& s, double budget, const char* name, int& failures) {
  Stepped r;
  Simulation& sim = *s.sim;
  const Simulation& view = sim;  // const reads: no connectivity rebuild
  const auto t0 = Clock::now();
  const double cpu0 = cpu_seconds();
  while (seconds_since(t0) < budget || r.steps < 2) {
    r.cell_steps += static_cast<int64_t>(view.organism().complex.cell_count());
    if (!sim.step()) {
      std::printf("  (%s: the run stopped at step %lld: %s)\n", name, static_cast<long long>(sim.steps_done()),
                  sim.error().message.c_str());
      ++failures;
      s.stopped = true;
      break;
    }
    ++r.steps;
  }
  r.seconds = seconds_since(t0);
  r.cpu_seconds = cpu_seconds() - cpu0;
  return r;
}

// The figures both benchmarks report of one measurement; each one's Measurement adds its own.
struct Common {
  int64_t steps = 0, cell_steps = 0;
  double rate = 0;    // cell-steps per second (wall clock)
  double cpu_ns = 0;  // process CPU time (all threads) per cell-step
  double stage[StageTimes::kStages] = {};  // seconds per stage
  double it_per_solve = 0, substeps = 0;   // CG iterations per protein solve, physics sub-steps per step
  size_t final_cells = 0;
  double stage_total() const {
    double sum = 0;
    for (double t : stage) sum += t;
    return sum;
  }
};

// What a simulation has counted so far (the figures are differences of two of these).
struct Snapshot {
  StageTimes times;
  Simulation::DiffusionStats diffusion;
  int64_t substeps = 0;
};
inline Snapshot snapshot(const Simulation& sim) { return {sim.times(), sim.diffusion_stats(), sim.physics_substeps()}; }

// The common figures of `run`, which started at `before`.
inline void fill(Common& m, const Simulation& sim, const Snapshot& before, const Stepped& run) {
  m.steps = run.steps, m.cell_steps = run.cell_steps;
  if (m.steps == 0) return;
  m.rate = static_cast<double>(m.cell_steps) / run.seconds;
  m.cpu_ns = 1e9 * run.cpu_seconds / static_cast<double>(m.cell_steps);
  for (int k = 0; k < StageTimes::kStages; ++k)
    m.stage[k] = sim.times().seconds[static_cast<size_t>(k)] - before.times.seconds[static_cast<size_t>(k)];
  const Simulation::DiffusionStats& after = sim.diffusion_stats();
  const int64_t solves = after.solves - before.diffusion.solves;
  m.it_per_solve = solves ? static_cast<double>(after.iterations - before.diffusion.iterations) / static_cast<double>(solves) : 0;
  m.substeps = static_cast<double>(sim.physics_substeps() - before.substeps) / static_cast<double>(m.steps);
  m.final_cells = sim.organism().complex.cell_count();
}

// Of one size's measurements in several rounds (each with a `rate`, cell-steps per second): the
// median round (the lower of two), and in `range` the slowest and fastest rates.
template <class Measurement>
Measurement median_round(std::vector<Measurement> rounds, std::string& range) {
  std::sort(rounds.begin(), rounds.end(), [](const Measurement& a, const Measurement& b) { return a.rate < b.rate; });
  char text[40];
  std::snprintf(text, sizeof text, "%.3g-%.3g", rounds.front().rate, rounds.back().rate);
  range = text;
  return rounds[(rounds.size() - 1) / 2];
}

}  // namespace sds::bench
