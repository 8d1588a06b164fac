// `sdsc run`: check and compile a genome, grow its embryo step by step, and
// write the outputs of spec §7. Printing and exit codes stay in sdsc.cpp.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "model/model.h"

namespace sds {

struct RunOptions {
  int64_t steps = -1;  // -1: world.steps
  std::vector<std::pair<std::string, double>> set;  // --set NAME=VALUE
  int64_t seed = -1;   // -1: world.seed
  int threads = 1;
  std::string out_dir;  // empty: out/<genome name>
  int64_t every = 0;    // 0: about 50 frames per run
  std::vector<std::string> formats;  // empty: vtu,csv,svg (2D)
  bool interpret = false;
  std::string color;    // array shading the pictures; empty: the first protein
  bool progress = false;  // a progress line on stderr
};

struct RunOutcome {
  int exit_code = 0;     // 0 ok, 2 bad option, 3 simulation failed
  std::string message;   // what to print when exit_code != 0
  int64_t steps = 0, frames = 0, cells = 0;
  std::string out_dir;
  uint64_t state_hash = 0;  // of the final state: equal runs have equal hashes
};

RunOutcome run_genome(const model::Model& m, const std::string& genome_path, const RunOptions& opt);

// What the runtime needs of a checked genome (world, proteins, names, which cell inputs its
// kernel reads), with the given parameter values; the kernel function is left for the caller
// to set.
struct GenomeSpec;
namespace ir {
struct Kernel;
}
void fill_genome_spec(const model::Model& m, const std::vector<double>& params, const ir::Kernel& kernel,
                      GenomeSpec& spec);

}  // namespace sds
