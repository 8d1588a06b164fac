// Replays files through the fuzz entry in an ordinary build, so the seed
// corpus and every saved reproducer (tests/fuzz/regressions/) stay fixed.
//   sds_fuzz_replay [--genomes DIR | DIR | FILE]...
// A DIR is walked recursively and every file in it is replayed; after
// --genomes only files ending in .genome are. An input that takes longer than
// SDS_REPLAY_SLOW_S seconds (default 20) counts as a hang.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "fuzz_frontend.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    bool genomes_only = false;
    if (a == "--genomes" && i + 1 < argc) {
      genomes_only = true;
      a = argv[++i];
    }
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      for (auto it = fs::recursive_directory_iterator(a, ec); !ec && it != fs::recursive_directory_iterator();
           it.increment(ec))
        if (it->is_regular_file(ec) && (!genomes_only || it->path().extension() == ".genome"))
          files.push_back(it->path());
    } else if (fs::is_regular_file(a, ec)) {
      files.push_back(a);
    } else {
      std::fprintf(stderr, "sds_fuzz_replay: no such file or directory: %s\n", a.c_str());
      return 2;
    }
  }
  // A directory may be given twice (tests/ holds fuzz/seeds/): replay each file once.
  std::set<fs::path> seen;
  std::vector<fs::path> unique;
  for (const fs::path& p : files) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(p, ec);
    if (seen.insert(ec ? p : c).second) unique.push_back(p);
  }
  files.swap(unique);
  if (files.empty()) {
    std::fprintf(stderr, "sds_fuzz_replay: nothing to replay\n");
    return 2;
  }
  double slow = 20;
  if (const char* s = std::getenv("SDS_REPLAY_SLOW_S")) slow = std::atof(s);
  int failures = 0;
  for (const fs::path& p : files) {
    std::ifstream in(p, std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "replay %s (%zu bytes)\n", p.c_str(), data.size());
    auto t0 = std::chrono::steady_clock::now();
    std::string problem = sds::fuzz::run_one(reinterpret_cast<const uint8_t*>(data.data()), data.size());
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (problem.empty() && secs > slow) problem = "took " + std::to_string(secs) + " s (a hang)";
    if (!problem.empty()) {
      std::fprintf(stderr, "FAIL %s: %s\n", p.c_str(), problem.c_str());
      ++failures;
    }
  }
  std::fprintf(stderr, "%zu inputs replayed, %d failed\n", files.size(), failures);
  return failures ? 1 : 0;
}
