// sdsc: the command line. Parses arguments, runs the driver, prints what it
// produced and maps the outcome to the spec's exit codes (0, 1, 2).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <chrono>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "driver/doc.h"
#include "driver/driver.h"
#include "driver/kernel_bench.h"
#include "jit/jit.h"
#include "lower/lower.h"
#include "run.h"
#include "support/stack.h"

#ifndef SDS_VERSION
#define SDS_VERSION "0.0.0"
#endif
#ifndef SDS_STDLIB_FROM_BIN  // the install layout's path from bin/ to the stdlib
#define SDS_STDLIB_FROM_BIN "../share/sds/stdlib"
#endif

namespace fs = std::filesystem;

namespace {

constexpr int kOk = 0, kGenomeErrors = 1, kUsage = 2, kInternal = 4;

struct Common {
  std::vector<std::string> include_dirs;
  std::string diagnostics = "text";
  std::string color = "auto";
  size_t error_limit = 50;
};

// `run` has its own --color (the array shading pictures, spec §7), so it
// leaves diagnostics colour on auto.
void add_common(CLI::App* cmd, Common& c, bool color_option = true) {
  cmd->add_option("-I,--include", c.include_dirs, "Directory searched for imports (after the importing file's)")
      ->type_name("DIR");
  cmd->add_option("--diagnostics", c.diagnostics, "How diagnostics are printed")
      ->check(CLI::IsMember({"text", "json"}))
      ->type_name("text|json");
  if (color_option) cmd->add_option("--color", c.color, "Colour diagnostics")->check(CLI::IsMember({"auto", "always", "never"}));
  cmd->add_option("--error-limit", c.error_limit, "Stop listing errors after N (0: list all)")
      ->check(CLI::Range(0, 1000000000))  // a size_t would take -1 as 2^64-1
      ->type_name("N");
}

std::vector<std::string> stdlib_dirs() {
  std::vector<std::string> dirs;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    fs::path installed = (exe.parent_path() / SDS_STDLIB_FROM_BIN).lexically_normal();
    if (fs::is_directory(installed, ec)) dirs.push_back(installed.string());
  }
#ifdef SDS_SOURCE_STDLIB_DIR
  // The source tree's stdlib serves the binary in the build tree; an installed copy of the
  // same binary must never read a developer's sources behind its own missing stdlib.
  std::error_code same_ec;
  if (!exe.empty() && fs::equivalent(exe.parent_path(), SDS_BUILD_BIN_DIR, same_ec) &&
      fs::is_directory(SDS_SOURCE_STDLIB_DIR, same_ec))
    dirs.push_back(SDS_SOURCE_STDLIB_DIR);
#endif
  return dirs;
}

sds::DriverOptions driver_options(const Common& c) {
  sds::DriverOptions o;
  o.paths.include_dirs = c.include_dirs;
  if (const char* p = std::getenv("SDS_PATH")) o.paths.sds_path = sds::SearchPaths::split_path_list(p);
  o.paths.stdlib_dirs = stdlib_dirs();
  return o;
}

void print_diagnostics(sds::Driver& d, const Common& c) {
  if (c.diagnostics == "json") {
    std::cout << d.diagnostics().render_json();
    return;
  }
  sds::RenderOptions ro;
  ro.color = c.color == "always" || (c.color == "auto" && isatty(STDERR_FILENO));
  ro.error_limit = c.error_limit;
  std::cerr << d.diagnostics().render_text(ro);
}

// Runs a compiler action on a large stack and turns internal errors into a
// report (exit 4) instead of a crash.
int guarded(const std::function<int()>& fn) {
  int rc = kInternal;
  try {
    sds::run_with_stack(size_t{512} << 20, [&] { rc = fn(); });
  } catch (const sds::InternalError& e) {
    std::cerr << "sdsc: internal error: " << e.what() << "\nThis is a bug in sdsc, not in your genome.\n";
    return kInternal;
  } catch (const std::bad_alloc&) {
    std::cerr << "sdsc: error: out of memory\n";
    return kInternal;
  } catch (const std::exception& e) {
    std::cerr << "sdsc: internal error: " << e.what() << "\nThis is a bug in sdsc, not in your genome.\n";
    return kInternal;
  } catch (...) {  // libraries may throw anything (ANTLR once threw a const char*)
    std::cerr << "sdsc: internal error: an unknown exception\nThis is a bug in sdsc, not in your genome.\n";
    return kInternal;
  }
  return rc;
}

// Front end (parse + check + lower) timed here; engines in bench_kernel.
int run_bench(const std::string& file, const Common& opts, int64_t cells, double seconds, bool json) {
  auto t0 = std::chrono::steady_clock::now();
  sds::Driver d(driver_options(opts));
  std::optional<sds::model::Model> m = d.check(file);
  if (!m) {
    print_diagnostics(d, opts);
    return kGenomeErrors;
  }
  sds::ir::Kernel k = sds::lower(*m, fs::path(file).stem().string());
  double front_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  sds::KernelBenchResult r = sds::bench_kernel(k, sds::model::default_params(*m), cells, seconds);
  if (!r.error.empty()) throw sds::InternalError("JIT failed: " + r.error);
  double interp = r.engines[0].cells_per_s, o0 = r.engines[1].cells_per_s, o2 = r.engines[2].cells_per_s;
  double compile_ms = front_ms + r.engines[2].compile_ms;
  if (json) {
    std::printf("{\"genome\": \"%s\", \"cells\": %lld, \"instructions\": %zu, \"compile_ms\": %.3f, "
                "\"front_end_ms\": %.3f, \"jit_o0_compile_ms\": %.3f, \"jit_o2_compile_ms\": %.3f, "
                "\"interpreter_cells_per_s\": %.6g, \"jit_o0_cells_per_s\": %.6g, \"jit_cells_per_s\": %.6g, "
                "\"speedup_vs_interpreter\": %.3f, \"max_rel_diff\": %.3g}\n",
                file.c_str(), static_cast<long long>(cells), k.insts.size(), compile_ms, front_ms,
                r.engines[1].compile_ms, r.engines[2].compile_ms, interp, o0, o2, o2 / interp, r.max_rel_diff);
    return kOk;
  }
  std::printf("%s: %lld synthetic cells, %zu IR instructions\n", file.c_str(), static_cast<long long>(cells),
              k.insts.size());
  std::printf("  %-12s %12s %16s %12s\n", "engine", "compile ms", "cells/s", "ns/cell");
  for (const sds::EngineTiming& e : r.engines)
    std::printf("  %-12s %12.2f %16.4g %12.2f\n", e.engine.c_str(), e.compile_ms, e.cells_per_s, e.ns_per_cell);
  std::printf("  source to callable kernel (-O2): %.2f ms (front end %.2f ms)\n", compile_ms, front_ms);
  std::printf("  JIT -O2 vs interpreter: %.1fx; largest relative difference: %.3g\n", o2 / interp, r.max_rel_diff);
  return kOk;
}

// `sdsc doc`: a module's documentation from its comments and declarations.
int run_doc(const std::string& name, const Common& opts) {
  sds::DriverOptions o = driver_options(opts);
  sds::ModuleLookup found = sds::find_module(name, o.paths);
  if (found.path.empty()) {
    std::vector<std::string> known = sds::available_modules(o.paths);
    std::string s = sds::closest_name(name, known);
    std::cerr << "sdsc doc: error: no module or genome file '" << name << "'"
              << (s.empty() ? "" : "; did you mean '" + s + "'?") << "\n";
    for (const std::string& t : found.tried) std::cerr << "  not found: " << t << "\n";
    std::string inside;  // `sdsc doc std` lists the modules of std
    for (const std::string& m : known)
      if (m.rfind(name + ".", 0) == 0) inside += (inside.empty() ? "" : ", ") + m;
    if (!inside.empty()) std::cerr << "  modules in '" << name << "': " << inside << "\n";
    return kGenomeErrors;
  }
  sds::Driver d(o);
  const sds::ast::File* f = d.parse(found.path);
  print_diagnostics(d, opts);
  if (!f) return kGenomeErrors;
  std::string title = found.path == name ? name : name + " (" + found.path + ")";
  std::cout << sds::render_doc(*f, d.sources(), title);
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sdsc: compile and grow organic forms from .genome files", "sdsc"};
  app.set_version_flag("--version", std::string("sdsc ") + SDS_VERSION);
  app.require_subcommand(1);

  Common check_opts, emit_opts;
  std::vector<std::string> check_files;
  auto* check = app.add_subcommand("check", "Parse and check genomes; print diagnostics only");
  check->add_option("FILE", check_files, "Genome files")->required();
  add_common(check, check_opts);

  std::string emit_file;
  bool emit_ast = false, emit_ir = false, emit_llvm = false, emit_asm = false;
  int emit_opt = 2;
  auto* emit = app.add_subcommand("emit", "Print what a compiler stage produced");
  emit->add_option("FILE", emit_file, "Genome file")->required();
  auto* stage = emit->add_option_group("stage", "What to print");
  stage->add_flag("--ast", emit_ast, "The syntax tree, with source ranges");
  stage->add_flag("--ir", emit_ir, "The kernel IR of one cell's step");
  stage->add_flag("--llvm", emit_llvm, "The optimised LLVM IR of the kernel");
  stage->add_flag("--asm", emit_asm, "The kernel's machine code for this CPU");
  stage->require_option(1);
  emit->add_option("-O,--opt", emit_opt, "Optimisation level for --llvm/--asm")->check(CLI::Range(0, 3));
  add_common(emit, emit_opts);

  Common run_opts;
  sds::RunOptions ro;
  std::string run_file, run_formats;
  std::vector<std::string> run_sets;
  auto* run = app.add_subcommand("run", "JIT-compile a genome and grow its organism");
  run->add_option("FILE", run_file, "Genome file")->required();
  run->add_option("--steps", ro.steps, "Number of steps (default: world.steps)")->check(CLI::NonNegativeNumber);
  run->add_option("--set", run_sets, "Override a param: NAME=VALUE (repeatable)")->type_name("NAME=VALUE");
  run->add_option("--seed", ro.seed, "Random seed (default: world.seed)")->check(CLI::NonNegativeNumber);
  run->add_option("--threads", ro.threads, "Threads for the kernel stage")->check(CLI::Range(1, 256));
  run->add_option("--out", ro.out_dir, "Output directory (default: out/<genome name>)")->type_name("DIR");
  run->add_option("--every", ro.every, "Write a frame every K steps (default: about 50 frames)")
      ->check(CLI::PositiveNumber)->type_name("K");
  run->add_option("--format", run_formats, "Outputs: vtu,ply,obj,svg,png,csv (default: vtu,csv,svg in 2D)");
  run->add_flag("--interpret", ro.interpret, "Run the reference interpreter instead of the JIT");
  run->add_option("--color", ro.color, "Array shading the pictures (default: the first protein)")->type_name("NAME");
  add_common(run, run_opts, false);

  Common bench_opts;
  std::string bench_file;
  int64_t bench_cells = 100000;
  double bench_seconds = 0.5;
  bool bench_json = false;
  auto* bench = app.add_subcommand("bench", "Time the genome's kernel on synthetic cells: interpreter, JIT -O0, JIT -O2");
  bench->add_option("FILE", bench_file, "Genome file")->required();
  bench->add_option("--cells", bench_cells, "Number of synthetic cells")->check(CLI::Range(int64_t{1}, int64_t{100000000}));
  bench->add_option("--seconds", bench_seconds, "Minimum time per engine")->check(CLI::Range(0.0, 600.0));
  bench->add_flag("--json", bench_json, "Print one JSON object instead of a table");
  add_common(bench, bench_opts);

  Common doc_opts;
  std::string doc_name;
  auto* doc = app.add_subcommand("doc", "Show a module's documentation: header comment, parameters, proteins, genes, tissues");
  doc->add_option("MODULE", doc_name, "A module name (std.limb) or a genome file")->required();
  add_common(doc, doc_opts);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kUsage;
  }

  if (*check) {
    return guarded([&] {
      sds::Driver d(driver_options(check_opts));
      bool ok = true;
      for (const std::string& f : check_files) ok &= d.check(f).has_value();
      print_diagnostics(d, check_opts);
      return ok && !d.diagnostics().has_errors() ? kOk : kGenomeErrors;
    });
  }
  if (*emit) {
    return guarded([&] {
      sds::Driver d(driver_options(emit_opts));
      if (emit_ast) {
        const sds::ast::File* f = d.parse(emit_file);
        print_diagnostics(d, emit_opts);
        if (!f) return kGenomeErrors;
        std::cout << sds::ast::print(*f, d.sources());
        return kOk;
      }
      std::optional<sds::model::Model> m = d.check(emit_file);
      print_diagnostics(d, emit_opts);
      if (!m) return kGenomeErrors;
      sds::ir::Kernel k = sds::lower(*m, fs::path(emit_file).stem().string());
      if (emit_ir) {
        std::cout << sds::ir::print(k);
        return kOk;
      }
      std::string err;
      std::string text = emit_llvm ? sds::emit_llvm(k, emit_opt, &err) : sds::emit_asm(k, emit_opt, &err);
      if (!err.empty()) throw sds::InternalError("code generation failed: " + err);
      std::cout << text;
      return kOk;
    });
  }
  if (*doc) return guarded([&] { return run_doc(doc_name, doc_opts); });
  if (*bench) {
    return guarded([&] { return run_bench(bench_file, bench_opts, bench_cells, bench_seconds, bench_json); });
  }
  if (*run) {
    for (const std::string& kv : run_sets) {
      size_t eq = kv.find('=');
      char* end = nullptr;
      double v = eq == std::string::npos ? 0 : std::strtod(kv.c_str() + eq + 1, &end);
      if (eq == std::string::npos || eq == 0 || end == kv.c_str() + eq + 1 || *end != '\0' || !std::isfinite(v)) {
        std::cerr << "sdsc run: error: --set takes NAME=VALUE with a number, not '" << kv << "'\n";
        return kUsage;
      }
      ro.set.emplace_back(kv.substr(0, eq), v);
    }
    for (size_t b = 0; b < run_formats.size();) {
      size_t e = run_formats.find(',', b);
      if (e == std::string::npos) e = run_formats.size();
      if (e > b) ro.formats.push_back(run_formats.substr(b, e - b));
      b = e + 1;
    }
    ro.progress = isatty(STDERR_FILENO);
    return guarded([&] {
      sds::Driver d(driver_options(run_opts));
      std::optional<sds::model::Model> m = d.check(run_file);
      print_diagnostics(d, run_opts);
      if (!m) return kGenomeErrors;
      sds::RunOutcome r = sds::run_genome(*m, run_file, ro);
      if (r.exit_code != 0) {
        std::cerr << "sdsc run: error: " << r.message << "\n";
        return r.exit_code;
      }
      std::cerr << run_file << ": " << r.steps << " steps, " << r.cells << " cells, " << r.frames
                << " frames written to " << r.out_dir << " (state hash " << std::hex << r.state_hash << std::dec
                << ")\n";
      return kOk;
    });
  }
  return kUsage;
}
