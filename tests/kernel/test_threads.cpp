// Kernels may be called from several threads on disjoint cell ranges: the
// result must be bit-identical to one call over all cells.
#include <catch2/catch.hpp>

#include <thread>

#include "kernel_harness.h"

using namespace sds;

TEST_CASE("a kernel called on disjoint ranges from several threads equals one call", "[kernel][threads]") {
  model::Model m;
  auto k = test::kernel_of_file(std::string(SDS_SOURCE_DIR) + "/tests/golden/ast/spec_example/spec_example.genome", &m);
  REQUIRE(k);
  const int64_t n = 20011;  // not a multiple of the thread count or vector width
  CellTable t = synthetic_cells(*k, n, 5);
  t.params = model::default_params(m);
  SdsCells in = t.view();
  SdsGlobals g{t.params.data(), 1.0, 0.01, 3, 11};
  std::string err;
  auto ck = test::jit(2).compile(*k, &err);
  REQUIRE(ck);
  OutputTable whole(*k, n);
  SdsOutputs wo = whole.view();
  ck->fn(&in, &g, &wo, 0, n);
  OutputTable interp_whole(*k, n);
  SdsOutputs iw = interp_whole.view();
  interpret(*k, in, g, iw, 0, n);
  for (int threads : {2, 3, 7}) {
    OutputTable parts(*k, n), interp_parts(*k, n);
    SdsOutputs po = parts.view(), io = interp_parts.view();
    std::vector<std::thread> pool;
    for (int w = 0; w < threads; ++w) {
      int64_t b = n * w / threads, e = n * (w + 1) / threads;
      pool.emplace_back([&, b, e] {
        ck->fn(&in, &g, &po, b, e);
        interpret(*k, in, g, io, b, e);
      });
    }
    for (auto& th : pool) th.join();
    for (int64_t i = 0; i < n; ++i) {
      REQUIRE(parts.values(i) == whole.values(i));
      REQUIRE(interp_parts.values(i) == interp_whole.values(i));
    }
  }
}
