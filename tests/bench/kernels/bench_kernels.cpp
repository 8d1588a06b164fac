// Kernel benchmark (issue: JIT kernels). For the spec's segmentation example
// and the limb genome, at 10^4, 10^5 and 10^6 cells: the interpreter, the JIT
// at -O0 and -O2, and a hand-written C++ kernel of the same genome (-O3
// -march=native); and the time from source text to a callable kernel.
// Prints a table and one JSON line. Not a test: nothing here asserts a time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "../step_common.h"
#include "driver/cell_table.h"
#include "driver/driver.h"
#include "driver/kernel_bench.h"
#include "handwritten.h"
#include "interp/interp.h"
#include "jit/jit.h"
#include "lower/lower.h"

using namespace sds;
using bench::Clock;
using bench::seconds_since;

namespace {

struct Genome {
  std::string name, path;
  SdsKernelFn hand;
};

}  // namespace

int main(int argc, char** argv) {
  double budget = argc > 1 ? std::atof(argv[1]) : 0.3;
  std::string root = SDS_SOURCE_DIR;
  std::vector<Genome> genomes = {
      {"segmentation (spec §3)", root + "/tests/golden/ast/spec_example/spec_example.genome", sds_hand_spec_example},
      {"limb", root + "/tests/bench/kernels/limb.genome", sds_hand_limb}};
  std::string err;
  auto jit0 = Jit::create(0, &err), jit2 = Jit::create(2, &err);
  if (!jit0 || !jit2) {
    std::fprintf(stderr, "JIT: %s\n", err.c_str());
    return 1;
  }
  std::string json = "{\"bench\":\"kernels\",\"results\":[";
  std::printf("%-24s %9s %12s %12s %12s %12s %9s %9s %10s\n", "genome", "cells", "interp c/s", "jit-O0 c/s",
              "jit-O2 c/s", "hand c/s", "O2/interp", "O2/hand", "hand diff");
  bool first = true;
  for (const Genome& g : genomes) {
    // Source text to a callable kernel, with a JIT already created (median of 7).
    std::vector<double> compile_ms, parts[4];
    for (int rep = 0; rep < 7; ++rep) {
      auto t = Clock::now();
      const bench::Prepared c = bench::prepare(g.path, "bench");
      double fe = seconds_since(t) * 1e3;
      auto ck = jit2->compile(c.kernel, &err);
      compile_ms.push_back(seconds_since(t) * 1e3);
      parts[0].push_back(fe);
      parts[1].push_back(ck->codegen_ms);
      parts[2].push_back(ck->optimize_ms);
      parts[3].push_back(ck->native_ms);
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const bench::Prepared c = bench::prepare(g.path, "bench");
    auto k0 = jit0->compile(c.kernel, &err);
    auto k2 = jit2->compile(c.kernel, &err);
    std::printf("%-24s compile: %.1f ms source -> callable (front end %.1f, IR->LLVM %.1f, passes %.1f, native %.1f)\n",
                g.name.c_str(), median(compile_ms), median(parts[0]), median(parts[1]), median(parts[2]),
                median(parts[3]));
    for (int64_t n : {int64_t{10000}, int64_t{100000}, int64_t{1000000}}) {
      CellTable t = synthetic_cells(c.kernel, n, 42);
      t.params = c.params;
      SdsCells in = t.view();
      SdsGlobals gl{t.params.data(), 1.5, 0.01, 7, 42};
      OutputTable o_int(c.kernel, n), o0(c.kernel, n), o2(c.kernel, n), oh(c.kernel, n);
      SdsOutputs vi = o_int.view(), v0 = o0.view(), v2 = o2.view(), vh = oh.view();
      double ti = best_pass_seconds([&] { interpret(c.kernel, in, gl, vi, 0, n); }, budget);
      double t0 = best_pass_seconds([&] { k0->fn(&in, &gl, &v0, 0, n); }, budget);
      double t2 = best_pass_seconds([&] { k2->fn(&in, &gl, &v2, 0, n); }, budget);
      double th = best_pass_seconds([&] { g.hand(&in, &gl, &vh, 0, n); }, budget);
      double diff_hand = 0, diff_jit = 0;
      for (int64_t i = 0; i < n; ++i) {
        diff_hand = std::max(diff_hand, max_relative_difference(o_int.values(i), oh.values(i)));
        diff_jit = std::max(diff_jit, max_relative_difference(o_int.values(i), o2.values(i)));
      }
      std::printf("%-24s %9lld %12.4g %12.4g %12.4g %12.4g %8.1fx %8.2fx %10.2g\n", g.name.c_str(),
                  static_cast<long long>(n), n / ti, n / t0, n / t2, n / th, ti / t2, t2 / th, diff_hand);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "%s{\"genome\":\"%s\",\"cells\":%lld,\"interpreter_cells_per_s\":%.6g,\"jit_o0_cells_per_s\":%.6g,"
                    "\"jit_cells_per_s\":%.6g,\"hand_cells_per_s\":%.6g,\"jit_vs_interpreter\":%.3f,"
                    "\"jit_time_vs_hand\":%.3f,\"compile_ms\":%.3f,\"jit_max_rel_diff\":%.3g,\"hand_max_rel_diff\":%.3g}",
                    first ? "" : ",", g.name.c_str(), static_cast<long long>(n), n / ti, n / t0, n / t2, n / th,
                    ti / t2, t2 / th, median(compile_ms), diff_jit, diff_hand);
      json += buf;
      first = false;
    }
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
