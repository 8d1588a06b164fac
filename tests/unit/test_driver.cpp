// The driver end to end, in process: reading, parsing, import resolution
// through -I / SDS_PATH / stdlib, import cycles, and unreadable inputs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "driver/driver.h"
#include "temp_dir.h"

using namespace sds;
using sds_test::TempDir;

namespace {
bool has_protein(const model::Model& m, const std::string& name) {
  return std::any_of(m.proteins.begin(), m.proteins.end(), [&](const model::Protein& p) { return p.name == name; });
}
bool has_gene(const model::Model& m, const std::string& name) {
  return std::any_of(m.genes.begin(), m.genes.end(), [&](const model::Gene& g) { return g.name == name; });
}
std::string messages(const Diagnostics& d) {
  std::string s;
  for (const Diagnostic& x : d.sorted()) s += x.message + "\n";
  return s;
}

const char* kMain =
    "import shapes.lib;\n"
    "protein Local { diffusion = 0.1; decay = 0.01; }\n"
    "gene g { when lib.Signal > 0.5; produce Local 0.1; }\n"
    "use lib.band(lib.Signal, low = 0.3) as b1;\n"
    "gene h { when b1.express and lib.pulse; consume lib.Signal 0.05; }\n";
const char* kLib =
    "protein Signal { diffusion = 0.2; decay = 0.05; }\n"
    "gene pulse { when Signal < 0.1; produce Signal 0.5; }\n"
    "module band(S: protein, low = 0.2, high = 0.5) {\n"
    "  protein Band { diffusion = 0; decay = 0.05; }\n"
    "  gene express { when S in [low, high]; produce Band 0.2; }\n"
    "}\n";
}  // namespace

TEST_CASE("driver: a genome importing a module through -I checks and merges it", "[driver]") {
  TempDir tmp;
  std::string main = tmp.write("proj/main.genome", kMain);
  tmp.write("inc/shapes/lib.genome", kLib);
  DriverOptions opt;
  opt.paths.include_dirs = {tmp.str("inc")};
  Driver d(opt);
  std::optional<model::Model> m = d.check(main);
  INFO(d.diagnostics().render_text());
  REQUIRE(m.has_value());
  CHECK_FALSE(d.diagnostics().has_errors());
  CHECK(d.sources().size() == 2);
  CHECK(has_protein(*m, "Local"));
  CHECK(has_protein(*m, "lib.Signal"));
  CHECK(has_protein(*m, "b1.Band"));
  CHECK(has_gene(*m, "g"));
  CHECK(has_gene(*m, "lib.pulse"));
  CHECK(has_gene(*m, "b1.express"));
  CHECK(has_gene(*m, "h"));
  CHECK_FALSE(m->runnable);
}

TEST_CASE("driver: without the -I directory the import is reported with what was tried", "[driver]") {
  TempDir tmp;
  std::string main = tmp.write("proj/main.genome", kMain);
  tmp.write("inc/shapes/lib.genome", kLib);
  Driver d(DriverOptions{});
  CHECK_FALSE(d.check(main).has_value());
  auto s = d.diagnostics().sorted();
  REQUIRE_FALSE(s.empty());
  CHECK(s[0].message == "cannot find imported module 'shapes.lib'");
  CHECK(s[0].range.begin == SourcePos{1, 8});
  CHECK(s[0].range.end == SourcePos{1, 18});
  REQUIRE(s[0].notes.size() == 1);
  CHECK(s[0].notes[0].message == "looked for: " + tmp.str("proj/shapes/lib.genome"));
  std::string text = d.diagnostics().render_text();
  CHECK(text.find(main + ":1:8: error: cannot find imported module 'shapes.lib'\n"
                         "import shapes.lib;\n"
                         "       ^~~~~~~~~~\n") == 0);
}

TEST_CASE("driver: the importing file's directory beats -I, which beats SDS_PATH and stdlib", "[driver]") {
  TempDir tmp;
  std::string main = tmp.write("proj/main.genome", "import m;\ngene g { when m.which_local; }\n");
  tmp.write("proj/m.genome", "gene which_local { }\n");
  tmp.write("inc/m.genome", "gene which_inc { }\n");
  tmp.write("sds/m.genome", "gene which_sds { }\n");
  tmp.write("lib/m.genome", "gene which_lib { }\n");
  DriverOptions opt;
  opt.paths.include_dirs = {tmp.str("inc")};
  opt.paths.sds_path = {tmp.str("sds")};
  opt.paths.stdlib_dirs = {tmp.str("lib")};
  {
    Driver d(opt);
    auto m = d.check(main);
    INFO(d.diagnostics().render_text());
    REQUIRE(m);
    CHECK(has_gene(*m, "m.which_local"));
  }
  std::filesystem::remove(tmp.path() / "proj/m.genome");
  {
    tmp.write("proj/main.genome", "import m;\ngene g { when m.which_inc; }\n");
    Driver d(opt);
    auto m = d.check(main);
    INFO(d.diagnostics().render_text());
    REQUIRE(m);
    CHECK(has_gene(*m, "m.which_inc"));
  }
  std::filesystem::remove(tmp.path() / "inc/m.genome");
  {
    tmp.write("proj/main.genome", "import m;\ngene g { when m.which_sds; }\n");
    Driver d(opt);
    auto m = d.check(main);
    INFO(d.diagnostics().render_text());
    REQUIRE(m);
    CHECK(has_gene(*m, "m.which_sds"));
  }
  std::filesystem::remove(tmp.path() / "sds/m.genome");
  {
    tmp.write("proj/main.genome", "import m;\ngene g { when m.which_lib; }\n");
    Driver d(opt);
    auto m = d.check(main);
    INFO(d.diagnostics().render_text());
    REQUIRE(m);
    CHECK(has_gene(*m, "m.which_lib"));
  }
}

TEST_CASE("driver: the real standard library resolves as std.segments", "[driver]") {
  TempDir tmp;
  std::string main = tmp.write("main.genome",
                               "import std.segments;\n"
                               "protein Hb { diffusion = 0.1; decay = 0.02; }\n"
                               "use segments.band(Hb, low = 0.3) as seg1;\n");
  DriverOptions opt;
  opt.paths.stdlib_dirs = {std::string(SDS_TEST_DATA) + "/../stdlib"};
  Driver d(opt);
  auto m = d.check(main);
  INFO(d.diagnostics().render_text());
  REQUIRE(m);
  CHECK(has_protein(*m, "seg1.Band"));
  CHECK(has_gene(*m, "seg1.express"));
}

TEST_CASE("driver: an import cycle is an error naming the chain", "[driver]") {
  TempDir tmp;
  std::string a = tmp.write("a.genome", "import \"b.genome\";\nprotein A { diffusion = 0; decay = 0; }\n");
  tmp.write("b.genome", "import \"c.genome\";\nprotein B { diffusion = 0; decay = 0; }\n");
  std::string c = tmp.write("c.genome", "import \"a.genome\";\nprotein C { diffusion = 0; decay = 0; }\n");
  Driver d(DriverOptions{});
  CHECK_FALSE(d.check(a).has_value());
  auto s = d.diagnostics().sorted();
  INFO(messages(d.diagnostics()));
  REQUIRE(s.size() == 1);
  CHECK(s[0].message == "import cycle: a.genome -> b.genome -> c.genome -> a.genome");
  CHECK(d.sources().file(s[0].range.file).path == c);
  CHECK(s[0].range.begin == SourcePos{1, 8});
  CHECK(d.diagnostics().error_count() == 1);
}

TEST_CASE("driver: a file importing itself is a cycle", "[driver]") {
  TempDir tmp;
  std::string a = tmp.write("self.genome", "import self;\n");
  Driver d(DriverOptions{});
  CHECK_FALSE(d.check(a).has_value());
  INFO(messages(d.diagnostics()));
  auto s = d.diagnostics().sorted();
  REQUIRE(s.size() == 1);
  CHECK(s[0].message == "import cycle: self.genome -> self.genome");
}

TEST_CASE("driver: a diamond import (two paths to one file) is not a cycle and loads once", "[driver]") {
  TempDir tmp;
  std::string main = tmp.write("main.genome", "import left;\nimport right;\ngene g { when left.L and right.R; }\n");
  tmp.write("left.genome", "import base;\ngene L { when base.P > 0.1; }\n");
  tmp.write("right.genome", "import base;\ngene R { when base.P < 0.9; }\n");
  tmp.write("base.genome", "protein P { diffusion = 0.1; decay = 0.1; }\n");
  Driver d(DriverOptions{});
  auto m = d.check(main);
  INFO(d.diagnostics().render_text());
  REQUIRE(m);
  CHECK(d.sources().size() == 4);  // base.genome read once
  // One protein, named by the first import path that reached it (left.base.P).
  REQUIRE(m->proteins.size() == 1);
  CHECK(m->proteins[0].name == "left.base.P");
}

TEST_CASE("driver: errors inside an imported file are reported in that file", "[driver]") {
  TempDir tmp;
  std::string main = tmp.write("main.genome", "import broken;\n");
  std::string lib = tmp.write("broken.genome", "gene g { when Nope > 1; }\n");
  Driver d(DriverOptions{});
  CHECK_FALSE(d.check(main).has_value());
  auto s = d.diagnostics().sorted();
  REQUIRE_FALSE(s.empty());
  bool in_lib = false;
  for (const auto& x : s)
    in_lib |= x.range.file != kNoFile && d.sources().file(x.range.file).path == lib &&
              x.message.find("unknown name 'Nope'") == 0;
  CHECK(in_lib);
}

TEST_CASE("driver: unreadable inputs are reported without a position", "[driver]") {
  TempDir tmp;
  Driver d(DriverOptions{});
  CHECK_FALSE(d.check(tmp.str("missing.genome")).has_value());
  CHECK_FALSE(d.check(tmp.str()).has_value());  // a directory
  auto s = d.diagnostics().sorted();
  REQUIRE(s.size() == 2);
  for (const auto& x : s) {
    CHECK(x.range.file == kNoFile);
    CHECK(x.range.begin.line == 0);
  }
  std::string text = d.diagnostics().render_text();
  CHECK(text.find("sdsc: error: cannot read '" + tmp.str("missing.genome") + "': no such file\n") != std::string::npos);
  CHECK(text.find("it is a directory, not a genome file") != std::string::npos);
}

TEST_CASE("driver: the file size limit", "[driver]") {
  TempDir tmp;
  std::string big = tmp.write("big.genome", std::string((2u << 20) + 10, ' '));
  DriverOptions opt;
  opt.max_file_bytes = 1u << 20;
  Driver d(opt);
  CHECK_FALSE(d.check(big).has_value());
  auto s = d.diagnostics().sorted();
  REQUIRE(s.size() == 1);
  CHECK(s[0].message.find("genomes are limited to 1 MiB") != std::string::npos);
}

TEST_CASE("driver: invalid UTF-8 is an error at the first bad byte", "[driver]") {
  TempDir tmp;
  std::string f = tmp.write("bad.genome", "// ok\n// é \xFF\n");
  Driver d(DriverOptions{});
  CHECK_FALSE(d.check(f).has_value());
  auto s = d.diagnostics().sorted();
  REQUIRE(s.size() == 1);
  CHECK(s[0].message == "invalid UTF-8 in the file (a genome is UTF-8 text)");
  CHECK(s[0].range.begin == SourcePos{2, 6});
}

TEST_CASE("driver: a clean runnable genome produces a runnable model", "[driver]") {
  TempDir tmp;
  std::string f = tmp.write("run.genome",
                            "param rate = 0.05 in [0, 1];\n"
                            "protein P { diffusion = 0.2; decay = rate; }\n"
                            "tissue epi, mes;\n"
                            "gene src { when x < -8; produce P 1; }\n"
                            "world { dimensions = 2; dt = 0.01; steps = 10; seed = 3; }\n"
                            "embryo { shape = disk(radius = 5, cells = 50); tissue mes where on_boundary; }\n");
  Driver d(DriverOptions{});
  auto m = d.check(f);
  INFO(d.diagnostics().render_text());
  REQUIRE(m);
  CHECK(m->runnable);
  CHECK(m->world.dimensions == 2);
  CHECK(m->world.steps == 10);
  CHECK(m->world.seed == 3);
  REQUIRE(m->tissues.size() == 2);
  CHECK(m->tissues[0].name == "epi");
  REQUIRE(m->params.size() == 1);
  CHECK(m->params[0].value == Approx(0.05));
  CHECK(m->shape.cells == 50);
}

TEST_CASE("driver: closed block comments anywhere are skipped; only an unclosed one is an error", "[driver]") {
  TempDir tmp;
  std::string ok = tmp.write("ok.genome",
                             "/* leading */ protein A { diffusion = 0; /* inline */ decay = 0; }\n"
                             "/**/ /***/ /* a ** b */ /*/ still a comment */\n"
                             "/* spans\n   lines * / ** */\n"
                             "gene g { when A > 0.5; } /* trailing */\n");
  {
    Driver d(DriverOptions{});
    auto m = d.check(ok);
    INFO(d.diagnostics().render_text());
    REQUIRE(m);
    CHECK(has_gene(*m, "g"));
  }
  std::string bad = tmp.write("bad.genome", "/* closed */ protein A { diffusion = 0; decay = 0; }\n/* open * /\n");
  Driver d(DriverOptions{});
  CHECK_FALSE(d.check(bad).has_value());
  auto s = d.diagnostics().sorted();
  REQUIRE(s.size() == 1);
  CHECK(s[0].message == "unterminated comment ('/*' without '*/')");
  CHECK(s[0].range.begin == SourcePos{2, 1});
}

TEST_CASE("driver: an empty or comment-only genome checks cleanly", "[driver]") {
  TempDir tmp;
  for (const char* text : {"", "\n\n", "// nothing\n", "/* nothing */"}) {
    std::string f = tmp.write("e.genome", text);
    Driver d(DriverOptions{});
    INFO("text: '" << text << "'");
    CHECK(d.check(f).has_value());
    CHECK_FALSE(d.diagnostics().has_errors());
  }
}
