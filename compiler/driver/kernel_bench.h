// `sdsc bench`: times one genome's kernel on synthetic cells with the
// interpreter and the JIT at -O0 and -O2, and checks that they agree.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ir/ir.h"

namespace sds {

struct EngineTiming {
  std::string engine;  // "interpreter", "jit-O0", "jit-O2"
  double compile_ms = 0;
  double cells_per_s = 0;
  double ns_per_cell = 0;
};

struct KernelBenchResult {
  int64_t cells = 0;
  double front_end_ms = 0;  // parse + check + lower (filled by the caller)
  std::vector<EngineTiming> engines;
  double max_rel_diff = 0;  // between the JIT (both levels) and the interpreter
  std::string error;        // non-empty: the JIT failed (an internal error)
};

// Runs each engine over all cells repeatedly for at least `min_seconds`.
KernelBenchResult bench_kernel(const ir::Kernel& k, const std::vector<double>& params, int64_t cells,
                               double min_seconds = 0.5);

// Seconds of the fastest of repeated calls of `pass` (after one warm-up call),
// repeating for at least `min_seconds` and at least 3 times.
double best_pass_seconds(const std::function<void()>& pass, double min_seconds);

// Largest relative difference between two output vectors (|a-b| / max(1, |a|)).
double max_relative_difference(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace sds
