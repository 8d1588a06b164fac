// 2D division throughput (issue 4 target: at least 10^5 divisions/s). Not a test. The first
// row is the same measurement as the `divisions:` line of sds_bench_step (20,000 internal
// divisions in random directions on a 182-ring disk, cells in shuffled order, rng seed 5,
// on_boundary() screening included), without building the JIT; the second divides the
// embryo's boundary cells (along and away, by the dispatch; found before timing). Run:
//   build/tests/sds_bench_divide2d [repeats]
// Prints a table (best wall time and this thread's CPU time over the repeats) and a JSON line.
#include "state_hash.h"
#include "mesh/embryo.h"
#include "topology/topology2d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>

using namespace sds;

namespace {

double thread_cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Row {
  const char* name;
  int done = 0, tried = 0;
  double seconds = INFINITY, cpu_seconds = INFINITY;
  std::size_t cells = 0;
  bool valid = true;
  std::uint64_t hash = 0;  // of the divided complex: equal hashes = the same divisions
};


// boundary == false: the sds_bench_step measurement. boundary == true: boundary cells only.
Row run(const Complex& embryo, bool boundary, int repeats) {
  Row row;
  row.name = boundary ? "boundary (along/away)" : "internal";
  for (int rep = 0; rep < repeats; ++rep) {
    Complex k = embryo;
    std::mt19937_64 rng(5);
    std::vector<CellIndex> cells = k.cells();
    std::shuffle(cells.begin(), cells.end(), rng);
    if (boundary)  // the boundary is ~1% of the cells: find them before timing
      cells.erase(std::remove_if(cells.begin(), cells.end(), [&](CellIndex c) { return !k.on_boundary(c); }), cells.end());
    std::uniform_real_distribution<double> u(0, 2 * M_PI);
    int done = 0, tried = 0;
    const int limit = boundary ? 2000 : 20000;
    auto t0 = std::chrono::steady_clock::now();
    double c0 = thread_cpu_seconds();
    for (CellIndex c : cells) {
      if (tried == limit) break;
      if (k.on_boundary(c) != boundary) continue;
      ++tried;
      double a = u(rng);
      done += topo2d::divide(k, c, Eigen::Vector2d(std::cos(a), std::sin(a))).ok;
    }
    double cpu = thread_cpu_seconds() - c0;
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    row.seconds = std::min(row.seconds, s);
    row.cpu_seconds = std::min(row.cpu_seconds, cpu);
    row.done = done, row.tried = tried, row.cells = k.cell_count();
    if (rep == 0) row.valid = k.validate().empty(), row.hash = bench::state_hash(k);
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const Complex embryo = mesh::disk_embryo(182, 1.0, 0.0, 1);
  std::printf("embryo: %zu cells; best of %d repeats\n", embryo.cell_count(), repeats);
  std::printf("%-24s %8s %8s %10s %14s %10s %16s %6s %18s\n", "kind", "done", "tried", "seconds", "divisions/s", "cpu s",
              "divisions/cpu-s", "valid", "state hash");
  std::string json = "{\"bench\":\"divide2d\",\"rows\":[";
  bool first = true;
  for (bool boundary : {false, true}) {
    Row r = run(embryo, boundary, repeats);
    std::printf("%-24s %8d %8d %10.4f %14.0f %10.4f %16.0f %6s %018llx\n", r.name, r.done, r.tried, r.seconds,
                r.done / r.seconds, r.cpu_seconds, r.done / r.cpu_seconds, r.valid ? "yes" : "NO",
                static_cast<unsigned long long>(r.hash));
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s{\"kind\":\"%s\",\"done\":%d,\"tried\":%d,\"per_second\":%.0f,\"per_cpu_second\":%.0f}",
                  first ? "" : ",", r.name, r.done, r.tried, r.done / r.seconds, r.done / r.cpu_seconds);
    json += buf;
    first = false;
    if (!r.valid) std::fprintf(stderr, "invalid complex after the %s divisions\n", r.name);
  }
  std::printf("%s]}\n", json.c_str());
  return 0;
}
