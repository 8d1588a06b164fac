// Full-step benchmark (issue 4): the 2D step of a genome at 10^3..10^6 cells,
// without divisions (segmentation) and with them (a growing genome), with the
// per-stage breakdown, bytes per cell, divisions per second and the machine's
// memory bandwidth (STREAM triad) measured in the same run. The segmentation sizes are
// measured in interleaved rounds (every size once per round, the triad at each round's
// start) and reported as the median round, and the 10^6 / 10^4 per-cell cost is taken
// within each round: this host's memory bandwidth swings ~2x within minutes, and one pass
// over the sizes let that decide the ratio. Prints a table and one JSON line. Not a test:
// nothing here asserts a time.
// usage: sds_bench_step [SECONDS] [MAX_CELLS] [THREADS] [MIN_CELLS] [CASE] [ROUNDS]
#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <cstdio>
#include <malloc.h>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../step_rounds.h"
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

// Bytes the allocator has handed out and not had back (heap and mmap'd blocks): unlike the
// resident set it falls when an organism is freed, so sizes built after others are counted too.
double allocated_bytes() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks) + static_cast<double>(info.hblkhd);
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

// Appends item to a list, after sep unless the list is empty.
void append(std::string& list, const char* sep, const std::string& item) {
  if (!list.empty()) list += sep;
  list += item;
}

std::string fmt_ratio(double q) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", q);
  return b;
}

// What one measurement of one organism gives: the common figures, and the diffusion solver's
// traffic, the share of steps whose physics reused its lists and the round's triad bandwidth.
struct Measurement : bench::Common {
  double diff_s = 0, diff_update_s = 0, diff_bytes = 0;
  double reused = 0, bandwidth = 0;  // the triad GB/s of the measurement's round
};

// One measurement of organism s: its steps for `budget` seconds and what they cost.
Measurement measure(bench::Sized& s, double budget, const char* name, int& failures) {
  Measurement m;
  const Simulation& sim = *s.sim;  // const reads: no connectivity rebuild
  const bench::Snapshot before = bench::snapshot(sim);
  const int64_t reused0 = sim.physics_lists_reused();
  bench::fill(m, sim, before, bench::step_for(s, budget, name, failures));
  if (m.steps == 0) return m;
  // (cpu_ns: robust against other load on the machine with one thread; with more it also counts
  // the workers' short spin between sections)
  const Simulation::DiffusionStats& diff1 = sim.diffusion_stats();
  m.diff_s = diff1.seconds - before.diffusion.seconds;
  m.diff_update_s = diff1.update_seconds - before.diffusion.update_seconds;
  m.diff_bytes = diff1.bytes - before.diffusion.bytes;
  m.reused = static_cast<double>(sim.physics_lists_reused() - reused0) / static_cast<double>(m.steps);
  return m;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

int main(int argc, char** argv) {
  double budget = argc > 1 ? std::atof(argv[1]) : 2.0;
  int64_t max_cells = argc > 2 ? std::atoll(argv[2]) : 1000000;
  int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  int64_t min_cells = argc > 4 ? std::atoll(argv[4]) : 1000;
  std::string only = argc > 5 ? argv[5] : "";  // run only the cases whose name contains this
  const int rounds = std::max(1, argc > 6 ? std::atoi(argv[6]) : 3);
  std::string root = SDS_SOURCE_DIR;
  // Segmentation is measured in `rounds` interleaved rounds (every size once per round, the
  // order reversed every other round, the triad bandwidth taken at the start of each), so the
  // host's slow and quiet phases fall on every size alike; the growing genome once per size
  // (it grows while measured).
  struct Case { const char* name; std::string path; int rounds; };
  std::vector<Case> cases = {{"segmentation (no divisions)", root + "/examples/segmentation.genome", rounds},
                             {"growth (divisions)", root + "/tests/e2e/run/grow.genome", 1}};
  std::string err;
  auto jit = Jit::create(2, &err);
  if (!jit) {
    std::fprintf(stderr, "JIT: %s\n", err.c_str());
    return 1;
  }
  double bw = triad_gbps();
  std::printf("memory bandwidth (STREAM triad): %.1f GB/s\n", bw);
  std::printf("threads: %d; rounds: %d (segmentation; each row is the round of median cell-steps/s, `range` the "
              "slowest and fastest rounds, `triad` the bandwidth measured at that round's start); cpu ns: the process's "
              "CPU time per cell-step (with one thread, robust against other load); B/cell: heap bytes the organism "
              "and its simulation hold per cell after the first step; diff: the diffusion solver's memory "
              "traffic (bytes counted per pass, see diffusion.h) per second, and as a fraction of the round's triad "
              "bandwidth; it/solve: CG iterations per protein solve; reuse: the fraction of steps whose physics "
              "reused the last step's incidence tables (no topology change between)\n",
              threads, rounds);
  std::printf("%-28s %9s %7s %12s %19s %9s %9s %9s %8s %8s %8s %8s %8s %8s %8s %7s %6s %7s %7s %6s\n", "genome", "cells",
              "steps", "cell-steps/s", "range", "ns/cell", "cpu ns", "B/cell", "kernel%", "protein%", "growth%",
              "action%", "physic%", "mesh%", "diffGB/s", "of bw", "triad", "it/solve", "substep", "reuse");
  std::string json = "{\"bench\":\"step\",\"threads\":" + std::to_string(threads) + ",\"rounds\":" +
                     std::to_string(rounds) + ",\"bandwidth_gbps\":" + std::to_string(bw) + ",\"results\":[";
  // Segmentation, per round: the cells and ns per cell-step of every size.
  std::vector<std::vector<std::pair<int64_t, double>>> seg_rounds;
  int failures = 0;
  bool first = true;
  for (const Case& c : cases) {
    if (!only.empty() && std::string(c.name).find(only) == std::string::npos) continue;
    Prepared p = bench::prepare(c.path, "bench");
    auto ck = jit->compile(p.kernel, &err);
    std::vector<bench::Sized> sizes;
    std::vector<double> bytes_per_cell;  // per size: heap bytes per cell after the first step
    for (int64_t n = min_cells; n <= max_cells; n *= 10) {
      model::Model m = p.model;
      m.shape.kind = model::ShapeKind::Disk;
      m.shape.cells = n;
      m.shape.a = 0.5 * std::sqrt(static_cast<double>(n));  // spacing about 1
      m.world.max_cells = std::max<int64_t>(m.world.max_cells, 100 * n);  // the genome's cap is for its own embryo
      const double heap0 = allocated_bytes();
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
      bench::Sized s;
      s.sim = std::make_unique<Simulation>(spec, std::move(*org), threads);
      s.cells = static_cast<int64_t>(static_cast<const Simulation&>(*s.sim).organism().complex.cell_count());
      if (!s.sim->step()) { std::fprintf(stderr, "step failed: %s\n", s.sim->error().message.c_str()); return 1; }
      bytes_per_cell.push_back((allocated_bytes() - heap0) / static_cast<double>(s.cells));
      sizes.push_back(std::move(s));
    }
    // per size, its measurement in every round
    std::vector<std::vector<Measurement>> got(sizes.size());
    for (int r = 0; r < c.rounds; ++r) {
      const double round_bw = r == 0 ? bw : triad_gbps();
      std::vector<std::pair<int64_t, double>> costs;
      for (size_t k = 0; k < sizes.size(); ++k) {
        const size_t i = r % 2 ? sizes.size() - 1 - k : k;
        if (sizes[i].stopped) continue;
        Measurement m = measure(sizes[i], budget, c.name, failures);
        if (m.steps == 0) continue;
        m.bandwidth = round_bw;
        costs.push_back({sizes[i].cells, 1e9 / m.rate});
        got[i].push_back(m);
      }
      if (c.path.find("segmentation") != std::string::npos) {
        std::sort(costs.begin(), costs.end());
        seg_rounds.push_back(costs);
      }
    }
    for (size_t i = 0; i < sizes.size(); ++i) {
      if (got[i].empty()) continue;
      std::string range;
      const Measurement m = bench::median_round(got[i], range);
      const double sum = m.stage_total();
      const double diff_gbps = m.diff_s > 0 ? m.diff_bytes / m.diff_s / 1e9 : 0;
      std::printf("%-28s %9lld %7lld %12.4g %19s %9.1f %9.1f %9.0f %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %7.1f%% %8.2f %6.0f%% %6.1f %7.1f %7.1f %5.0f%%\n",
                  c.name, static_cast<long long>(sizes[i].cells), static_cast<long long>(m.steps), m.rate, range.c_str(),
                  1e9 / m.rate, m.cpu_ns, bytes_per_cell[i], 100 * m.stage[0] / sum, 100 * m.stage[1] / sum,
                  100 * m.stage[2] / sum, 100 * m.stage[3] / sum, 100 * m.stage[4] / sum, 100 * m.stage[5] / sum,
                  diff_gbps, 100 * diff_gbps / m.bandwidth, m.bandwidth, m.it_per_solve, m.substeps, 100 * m.reused);
      std::fflush(stdout);
      std::string rates;
      for (const Measurement& g : got[i]) append(rates, ",", std::to_string(g.rate));
      char buf[1100];
      std::snprintf(buf, sizeof buf,
                    "%s{\"genome\":\"%s\",\"cells\":%lld,\"final_cells\":%zu,\"steps\":%lld,\"cell_steps_per_s\":%.6g,"
                    "\"rounds_cell_steps_per_s\":[%s],"
                    "\"ns_per_cell_step\":%.4g,\"cpu_ns_per_cell_step\":%.4g,\"bytes_per_cell\":%.0f,\"stage_seconds\":{\"kernel\":%.4g,\"proteins\":%.4g,"
                    "\"growth\":%.4g,\"actions\":%.4g,\"physics\":%.4g,\"mesh\":%.4g},\"diffusion\":{\"solve_seconds\":%.4g,"
                    "\"update_seconds\":%.4g,\"bytes\":%.6g,\"gbps\":%.4g,\"fraction_of_bandwidth\":%.4g,"
                    "\"iterations_per_solve\":%.3g},\"bandwidth_gbps\":%.4g,\"physics_substeps_per_step\":%.3g,\"physics_lists_reused\":%.3g}",
                    first ? "" : ",", c.name, static_cast<long long>(sizes[i].cells), m.final_cells,
                    static_cast<long long>(m.steps), m.rate, rates.c_str(), 1e9 / m.rate, m.cpu_ns, bytes_per_cell[i],
                    m.stage[0], m.stage[1], m.stage[2], m.stage[3], m.stage[4], m.stage[5], m.diff_s, m.diff_update_s,
                    m.diff_bytes, diff_gbps, diff_gbps / m.bandwidth, m.it_per_solve, m.bandwidth, m.substeps, m.reused);
      json += buf;
      first = false;
    }
  }
  // Scaling: per-cell cost at the largest size against ~10^4 cells (segmentation), per round
  // (both sizes measured within the same round), and the median over the rounds.
  std::vector<double> ratios;
  int64_t small = 0, big = 0;
  for (const auto& costs : seg_rounds) {
    if (costs.empty()) continue;
    for (const auto& [cells, ns] : costs)
      if (cells >= 5000 && cells < 50000 && costs.back().first > cells) {
        ratios.push_back(costs.back().second / ns);
        small = cells, big = costs.back().first;
      }
  }
  const double ratio = median(ratios);
  if (!ratios.empty()) {
    std::string each;
    for (double q : ratios) append(each, ", ", fmt_ratio(q));
    std::printf("per-cell cost at %lld cells / at %lld cells (segmentation), median of %zu rounds: %.2f (rounds: %s)\n",
                static_cast<long long>(big), static_cast<long long>(small), ratios.size(), ratio, each.c_str());
  }
  std::string round_ratios;
  for (double q : ratios) append(round_ratios, ",", std::to_string(q));
  json += "],\"scaling_ratio\":" + std::to_string(ratio) + ",\"scaling_ratio_rounds\":[" + round_ratios +
          "],\"failed_runs\":" + std::to_string(failures);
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
