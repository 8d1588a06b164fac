// Division throughput in 3D (issue 5 target: at least 3e4 divisions/s). Not a test: run
// build/tests/runtime3d/sds_bench_divide3d [divisions per size] [repeats] [largest embryo]. Prints a table and
// one JSON line.
#include "../runtime/bench/state_hash.h"
#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <ctime>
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
  double seconds, cpu_seconds;  // wall (best of the repeats) and this thread's CPU time
  double quality_cpu_seconds;   // one improve_quality() call on the divided complex (CPU)
  std::uint64_t hash;           // of the divided complex (before improve_quality): same hash, same divisions
};


double thread_cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Divides `divisions` distinct random cells of a fresh sphere embryo of about `cells` cells (each
// cell at most once, as in a growing tissue where physics restores shape between divisions),
// in random directions; the best of `repeats` timings on copies of the same embryo.
Row measure(int cells, long divisions, int repeats) {
  const Complex embryo = mesh3d::sphere(std::cbrt(cells / 1000.0) * 5.0, cells);
  Rng rng{std::uint64_t(cells)};
  std::vector<CellIndex> who = embryo.cells();
  for (std::size_t i = who.size(); i > 1; --i) std::swap(who[i - 1], who[std::size_t(rng.uniform() * i)]);
  who.resize(std::min<std::size_t>(who.size(), std::size_t(divisions)));
  std::vector<Eigen::Vector3d> dirs(who.size());
  for (auto& d : dirs) d = Eigen::Vector3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
  Row row{int(embryo.cell_count()), long(who.size()), 0, INFINITY, INFINITY, INFINITY, 0};
  for (int rep = 0; rep < repeats; ++rep) {
    Complex k = embryo;
    long failed = 0;
    auto t0 = std::chrono::steady_clock::now();
    double c0 = thread_cpu_seconds();
    for (std::size_t i = 0; i < who.size(); ++i) failed += !topo3d::divide(k, who[i], dirs[i]).ok;
    double cpu = thread_cpu_seconds() - c0;
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s < row.seconds) row.seconds = s, row.failed = failed;
    row.cpu_seconds = std::min(row.cpu_seconds, cpu);
    if (rep == 0) row.hash = sds::bench::state_hash(k);
    // The mesh stage's quality pass on the grown complex (what a 3D step pays per step).
    double q0 = thread_cpu_seconds();
    topo3d::improve_quality(k);
    row.quality_cpu_seconds = std::min(row.quality_cpu_seconds, thread_cpu_seconds() - q0);
    if (rep == 0 && !k.validate().empty()) std::fprintf(stderr, "invalid complex after the benchmark at %d cells\n", cells);
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  long divisions = argc > 1 ? std::stol(argv[1]) : 20000;
  int repeats = argc > 2 ? std::stoi(argv[2]) : 5;
  int largest = argc > 3 ? std::stoi(argv[3]) : 100000;
  // The machine may be shared: CPU time of this thread is the steadier measure.
  std::printf("%12s %10s %8s %10s %14s %10s %18s %16s %18s\n", "start cells", "divisions", "failed", "seconds", "divisions/s",
              "cpu s", "divisions/cpu-s", "quality cpu ms", "state hash");
  std::string json = "{\"bench\":\"divide3d\",\"rows\":[";
  bool first = true;
  for (int cells : {1000, 10000, 100000}) {
    if (cells > largest) break;
    Row r = measure(cells, divisions, repeats);
    double rate = (r.divisions - r.failed) / r.seconds, cpu_rate = (r.divisions - r.failed) / r.cpu_seconds;
    std::printf("%12d %10ld %8ld %10.4f %14.0f %10.4f %18.0f %16.2f %018llx\n", r.start_cells, r.divisions, r.failed,
                r.seconds, rate, r.cpu_seconds, cpu_rate, 1e3 * r.quality_cpu_seconds,
                static_cast<unsigned long long>(r.hash));
    char buf[384];
    std::snprintf(buf, sizeof buf,
                  "%s{\"start_cells\":%d,\"divisions\":%ld,\"failed\":%ld,\"seconds\":%.6f,\"per_second\":%.0f,"
                  "\"cpu_seconds\":%.6f,\"per_cpu_second\":%.0f,\"quality_cpu_seconds\":%.6f}",
                  first ? "" : ",", r.start_cells, r.divisions, r.failed, r.seconds, rate, r.cpu_seconds, cpu_rate,
                  r.quality_cpu_seconds);
    json += buf;
    first = false;
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
