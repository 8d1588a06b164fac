#include "driver/kernel_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

#include "driver/cell_table.h"
#include "interp/interp.h"
#include "jit/jit.h"

namespace sds {

namespace {
using Clock = std::chrono::steady_clock;

}  // namespace

double best_pass_seconds(const std::function<void()>& pass, double min_seconds) {
  pass();
  double best = 1e300, total = 0;
  int reps = 0;
  while (total < min_seconds || reps < 3) {
    auto t0 = Clock::now();
    pass();
    double s = std::chrono::duration<double>(Clock::now() - t0).count();
    best = std::min(best, s);
    total += s;
    if (++reps > 10000) break;
  }
  return best;
}

double max_relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) && std::isnan(b[i])) continue;
    if (a[i] == b[i]) continue;
    double d = std::fabs(a[i] - b[i]) / std::max(1.0, std::fabs(a[i]));
    if (std::isnan(d)) d = INFINITY;
    worst = std::max(worst, d);
  }
  return worst;
}

KernelBenchResult bench_kernel(const ir::Kernel& k, const std::vector<double>& params, int64_t cells,
                               double min_seconds) {
  KernelBenchResult r;
  r.cells = cells;
  CellTable t = synthetic_cells(k, cells, 12345);
  t.params = params;
  SdsCells in = t.view();
  SdsGlobals g{t.params.data(), 1.5, 0.01, 7, 42};

  OutputTable ref(k, cells);
  SdsOutputs ref_out = ref.view();
  double s = best_pass_seconds([&] { interpret(k, in, g, ref_out, 0, cells); }, min_seconds);
  r.engines.push_back({"interpreter", 0, cells / s, 1e9 * s / cells});

  for (int level : {0, 2}) {
    std::string err;
    auto t0 = Clock::now();
    auto jit = Jit::create(level, &err);
    std::unique_ptr<CompiledKernel> ck = jit ? jit->compile(k, &err) : nullptr;
    double compile_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (!ck) {
      r.error = err;
      return r;
    }
    OutputTable out(k, cells);
    SdsOutputs o = out.view();
    double js = best_pass_seconds([&] { ck->fn(&in, &g, &o, 0, cells); }, min_seconds);
    r.engines.push_back({level == 0 ? "jit-O0" : "jit-O2", compile_ms, cells / js, 1e9 * js / cells});
    for (int64_t i = 0; i < cells; ++i)
      r.max_rel_diff = std::max(r.max_rel_diff, max_relative_difference(ref.values(i), out.values(i)));
  }
  return r;
}

}  // namespace sds
