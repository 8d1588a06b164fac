// Division throughput in 3D (issue 5 target: at least 3e4 divisions/s). Not a test: run
// build/tests/runtime3d/sds_bench_divide3d. Prints a table and one JSON line.
#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

using namespace sds;

namespace {

struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) / double(1ull << 53); }
};

struct Row {
  int start_cells;
  long divisions, failed;
  double seconds;
};

Row bench(int cells, long divisions) {
  Complex k = mesh3d::sphere(std::cbrt(cells / 1000.0) * 5.0, cells);
  Rng rng{std::uint64_t(cells)};
  long failed = 0;
  // Pick cells and directions up front so the timed loop is the divisions only.
  std::vector<CellIndex> who(divisions);
  std::vector<Eigen::Vector3d> dirs(divisions);
  const std::size_t slots = k.cell_slots();
  for (long i = 0; i < divisions; ++i) {
    who[i] = CellIndex(rng.uniform() * slots);
    dirs[i] = Eigen::Vector3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
  }
  auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < divisions; ++i) failed += !topo3d::divide(k, who[i], dirs[i]).ok;
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!k.validate().empty()) std::fprintf(stderr, "invalid complex after the benchmark at %d cells\n", cells);
  return {int(k.cell_count() - (divisions - failed)), divisions, failed, s};
}

}  // namespace

int main(int argc, char** argv) {
  long divisions = argc > 1 ? std::stol(argv[1]) : 20000;
  std::printf("%12s %10s %8s %10s %14s\n", "start cells", "divisions", "failed", "seconds", "divisions/s");
  std::string json = "{\"bench\":\"divide3d\",\"rows\":[";
  bool first = true;
  for (int cells : {1000, 10000, 100000}) {
    Row r = bench(cells, divisions);
    double rate = (r.divisions - r.failed) / r.seconds;
    std::printf("%12d %10ld %8ld %10.4f %14.0f\n", r.start_cells, r.divisions, r.failed, r.seconds, rate);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s{\"start_cells\":%d,\"divisions\":%ld,\"failed\":%ld,\"seconds\":%.6f,\"per_second\":%.0f}",
                  first ? "" : ",", r.start_cells, r.divisions, r.failed, r.seconds, rate);
    json += buf;
    first = false;
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
