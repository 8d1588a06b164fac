// Test harness: compile genome text to a kernel and run it with every engine.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "driver/cell_table.h"
#include "driver/driver.h"
#include "interp/interp.h"
#include "jit/jit.h"
#include "lower/lower.h"

namespace sds::test {

// Checks genome text (written to a temporary file) and lowers it; nullopt
// with the rendered diagnostics in *errors when it does not check.
inline std::optional<ir::Kernel> kernel_of(const std::string& text, std::string* errors = nullptr,
                                           model::Model* model_out = nullptr) {
  namespace fs = std::filesystem;
  static int counter = 0;
  fs::path p = fs::temp_directory_path() / ("sds_kernel_test_" + std::to_string(::getpid()) + "_" +
                                            std::to_string(counter++) + ".genome");
  { std::ofstream(p) << text; }
  Driver d(DriverOptions{});
  std::optional<model::Model> m = d.check(p.string());
  fs::remove(p);
  if (!m) {
    if (errors) *errors = d.diagnostics().render_text();
    return std::nullopt;
  }
  if (model_out) *model_out = *m;
  return lower(*m, "test");
}

inline std::optional<ir::Kernel> kernel_of_file(const std::string& path, model::Model* model_out = nullptr) {
  DriverOptions o;
  o.paths.stdlib_dirs = {std::string(SDS_SOURCE_DIR) + "/stdlib"};
  Driver d(o);
  std::optional<model::Model> m = d.check(path);
  if (!m) return std::nullopt;
  if (model_out) *model_out = *m;
  return lower(*m, std::filesystem::path(path).stem().string());
}

// One JIT per optimisation level for the whole test run.
inline Jit& jit(int level) {
  static std::unique_ptr<Jit> jits[4];
  if (!jits[level]) {
    std::string err;
    jits[level] = Jit::create(level, &err);
    if (!jits[level]) throw std::runtime_error("JIT: " + err);
  }
  return *jits[level];
}

}  // namespace sds::test
