// The JIT (at -O0 and -O2) agrees with the reference interpreter on every
// output, to 1e-12 relative, for every genome in the repository and for
// thousands of random genomes.
#include <catch2/catch.hpp>

#include <filesystem>

#include "driver/kernel_bench.h"
#include "genome_gen.h"
#include "kernel_harness.h"

namespace fs = std::filesystem;
using namespace sds;

namespace {

constexpr double kTolerance = 1e-12;

// Runs interpreter and JIT on n synthetic cells (on an inner range, so cells
// outside [begin, end) must stay untouched) and returns the worst difference.
double compare_engines(const ir::Kernel& k, int64_t n, uint64_t seed, std::string* where) {
  CellTable t = synthetic_cells(k, n, seed);
  SdsCells in = t.view();
  SdsGlobals g{t.params.data(), 0.75, 0.01, seed, 3};
  int64_t begin = n > 4 ? 1 : 0, end = n > 4 ? n - 1 : n;
  OutputTable ref(k, n);
  SdsOutputs ro = ref.view();
  interpret(k, in, g, ro, begin, end);
  double worst = 0;
  for (int level : {0, 2}) {
    std::string err;
    auto ck = test::jit(level).compile(k, &err);
    if (!ck) FAIL("JIT -O" << level << " failed: " << err);
    OutputTable out(k, n);
    SdsOutputs oo = out.view();
    ck->fn(&in, &g, &oo, begin, end);
    for (int64_t i = 0; i < n; ++i) {
      double d = max_relative_difference(ref.values(i), out.values(i));
      if (d > worst) {
        worst = d;
        *where = "-O" + std::to_string(level) + " cell " + std::to_string(i);
      }
    }
  }
  return worst;
}

std::vector<fs::path> repository_genomes() {
  std::vector<fs::path> out;
  fs::path root = SDS_SOURCE_DIR;
  for (const char* dir : {"examples", "stdlib", "tests"})
    for (const auto& e : fs::recursive_directory_iterator(root / dir))
      if (e.path().extension() == ".genome") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("JIT agrees with the interpreter on every genome in the repository", "[kernel][equivalence]") {
  int checked = 0;
  for (const fs::path& p : repository_genomes()) {
    if (p.string().find("/fuzz/") != std::string::npos) continue;  // raw fuzz inputs
    model::Model m;
    auto k = test::kernel_of_file(p.string(), &m);
    if (!k) continue;  // error tests and helper files do not check; that is their point
    for (int64_t n : {1, 7, 300}) {
      std::string where;
      double d = compare_engines(*k, n, 1000 + checked, &where);
      INFO(p.string() << " n=" << n << " worst at " << where);
      CHECK(d <= kTolerance);
    }
    ++checked;
  }
  INFO("genomes checked: " << checked);
  CHECK(checked >= 5);
}

TEST_CASE("JIT agrees with the interpreter on random genomes", "[kernel][equivalence][random]") {
  int count = 2000;
  if (const char* e = std::getenv("SDS_EQUIV_GENOMES")) count = std::atoi(e);
  test::GenomeGenerator gen(20261212);
  int failures = 0;
  for (int i = 0; i < count; ++i) {
    std::string text = gen.genome();
    std::string errors;
    auto k = test::kernel_of(text, &errors);
    if (!k) FAIL("the generator made an invalid genome:\n" << text << "\n" << errors);
    std::string where;
    double d = compare_engines(*k, 40, static_cast<uint64_t>(i), &where);
    if (d > kTolerance && ++failures <= 3) {
      INFO("genome " << i << " worst " << d << " at " << where << "\n" << text);
      CHECK(d <= kTolerance);
    }
  }
  CHECK(failures == 0);
}
