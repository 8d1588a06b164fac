// What the 2D and 3D step benchmarks (and the kernel benchmark) share: wall-clock and CPU-time
// helpers, and a genome checked (with the source tree's stdlib, as the examples import std.*) and
// lowered to its kernel IR. The step benchmarks' rounds: step_rounds.h.
#pragma once

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "driver/driver.h"
#include "lower/lower.h"

namespace sds::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// CPU time used by the whole process so far (all threads, user + system).
inline double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Prepared {
  model::Model model;
  ir::Kernel kernel;
  std::vector<double> params;
};

// Exits with the rendered diagnostics if the genome does not check.
inline Prepared prepare(const std::string& path, const std::string& kernel_name) {
  DriverOptions options;
  options.paths.stdlib_dirs = {std::string(SDS_SOURCE_DIR) + "/stdlib"};
  Driver d(options);
  auto m = d.check(path);
  if (!m) {
    std::fprintf(stderr, "%s", d.diagnostics().render_text().c_str());
    std::exit(1);
  }
  return {*m, lower(*m, kernel_name), model::default_params(*m)};
}

}  // namespace sds::bench
