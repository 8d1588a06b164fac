// sdsc: the command line. Parses arguments, runs the driver, prints what it
// produced and maps the outcome to the spec's exit codes (0, 1, 2).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "driver/driver.h"
#include "support/stack.h"

#ifndef SDS_VERSION
#define SDS_VERSION "0.0.0"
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

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("-I,--include", c.include_dirs, "Directory searched for imports (after the importing file's)")
      ->type_name("DIR");
  cmd->add_option("--diagnostics", c.diagnostics, "How diagnostics are printed")
      ->check(CLI::IsMember({"text", "json"}))
      ->type_name("text|json");
  cmd->add_option("--color", c.color, "Colour diagnostics")->check(CLI::IsMember({"auto", "always", "never"}));
  cmd->add_option("--error-limit", c.error_limit, "Stop listing errors after N (0: list all)")->type_name("N");
}

std::vector<std::string> stdlib_dirs() {
  std::vector<std::string> dirs;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    fs::path installed = exe.parent_path().parent_path() / "share" / "sds" / "stdlib";
    if (fs::is_directory(installed, ec)) dirs.push_back(installed.string());
  }
#ifdef SDS_SOURCE_STDLIB_DIR
  if (fs::is_directory(SDS_SOURCE_STDLIB_DIR, ec)) dirs.push_back(SDS_SOURCE_STDLIB_DIR);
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
  }
  return rc;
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
  bool emit_ast = false;
  auto* emit = app.add_subcommand("emit", "Print what a compiler stage produced");
  emit->add_option("FILE", emit_file, "Genome file")->required();
  auto* stage = emit->add_option_group("stage", "What to print");
  stage->add_flag("--ast", emit_ast, "The syntax tree, with source ranges");
  stage->require_option(1);
  add_common(emit, emit_opts);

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
      const sds::ast::File* f = d.parse(emit_file);
      print_diagnostics(d, emit_opts);
      if (!f) return kGenomeErrors;
      if (emit_ast) std::cout << sds::ast::print(*f, d.sources());
      return kOk;
    });
  }
  return kUsage;
}
