// Import resolution: search order, string imports, the `tried` list, SDS_PATH
// splitting and the name an import binds.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "sema/imports.h"
#include "temp_dir.h"

using namespace sds;
using sds_test::TempDir;
namespace fs = std::filesystem;

namespace {
ast::Import module_import(std::vector<std::string> parts, std::string alias = "") {
  ast::Import i;
  i.module.parts = std::move(parts);
  i.alias = std::move(alias);
  return i;
}
ast::Import path_import(std::string path, std::string alias = "") {
  ast::Import i;
  i.is_path = true;
  i.path = std::move(path);
  i.alias = std::move(alias);
  return i;
}

// A tree with std/seg.genome in every place the resolver looks.
struct Tree {
  TempDir tmp;
  std::string main, local, inc1, inc2, sds1, sds2, lib;
  SearchPaths paths;
  Tree() {
    main = tmp.write("proj/main.genome", "");
    local = tmp.write("proj/std/seg.genome", "// local\n");
    inc1 = tmp.write("inc1/std/seg.genome", "// inc1\n");
    inc2 = tmp.write("inc2/std/seg.genome", "// inc2\n");
    sds1 = tmp.write("sds1/std/seg.genome", "// sds1\n");
    sds2 = tmp.write("sds2/std/seg.genome", "// sds2\n");
    lib = tmp.write("stdlib/std/seg.genome", "// stdlib\n");
    paths.include_dirs = {tmp.str("inc1"), tmp.str("inc2")};
    paths.sds_path = {tmp.str("sds1"), tmp.str("sds2")};
    paths.stdlib_dirs = {tmp.str("stdlib")};
  }
  ImportResolution resolve() const { return resolve_import(main, module_import({"std", "seg"}), paths); }
};
}  // namespace

TEST_CASE("search order: importing dir, then -I in order, then SDS_PATH in order, then stdlib", "[imports]") {
  Tree t;
  std::vector<std::string> expected = {t.local, t.inc1, t.inc2, t.sds1, t.sds2, t.lib};
  for (size_t k = 0; k < expected.size(); ++k) {
    INFO("with the first " << k << " candidates removed");
    ImportResolution r = t.resolve();
    CHECK(r.path == expected[k]);
    CHECK(r.tried.size() == k + 1);  // stops at the first hit
    fs::remove(expected[k]);
  }
  ImportResolution none = t.resolve();
  CHECK(none.path.empty());
  CHECK(none.tried == expected);  // every candidate, in order
}

TEST_CASE("the tried list names every candidate even when nothing exists", "[imports]") {
  TempDir tmp;
  std::string main = tmp.write("a/main.genome", "");
  SearchPaths p;
  p.include_dirs = {tmp.str("i")};
  p.sds_path = {tmp.str("s")};
  p.stdlib_dirs = {tmp.str("lib1"), tmp.str("lib2")};
  ImportResolution r = resolve_import(main, module_import({"x", "y", "z"}), p);
  CHECK(r.path.empty());
  CHECK(r.tried == std::vector<std::string>{tmp.str("a/x/y/z.genome"), tmp.str("i/x/y/z.genome"),
                                            tmp.str("s/x/y/z.genome"), tmp.str("lib1/x/y/z.genome"),
                                            tmp.str("lib2/x/y/z.genome")});
}

TEST_CASE("a directory named like the module is not a module", "[imports]") {
  TempDir tmp;
  std::string main = tmp.write("main.genome", "");
  fs::create_directories(tmp.path() / "seg.genome");  // a directory
  std::string real = tmp.write("inc/seg.genome", "");
  SearchPaths p;
  p.include_dirs = {tmp.str("inc")};
  ImportResolution r = resolve_import(main, module_import({"seg"}), p);
  CHECK(r.path == real);
  CHECK(r.tried.size() == 2);
}

TEST_CASE("a module in the importing file's directory is found relative to that file, not the cwd", "[imports]") {
  TempDir tmp;
  std::string lib = tmp.write("deep/er/lib/util.genome", "");
  std::string importer = tmp.write("deep/er/lib/main.genome", "");
  ImportResolution r = resolve_import(importer, module_import({"util"}), SearchPaths{});
  CHECK(r.path == lib);
  // A relative importing path resolves too (from the cwd) and the result is canonical.
  fs::path saved = fs::current_path();
  fs::current_path(tmp.path() / "deep");
  ImportResolution rel = resolve_import("er/lib/main.genome", module_import({"util"}), SearchPaths{});
  fs::current_path(saved);
  CHECK(rel.path == lib);
}

TEST_CASE("string imports are relative to the importing file", "[imports]") {
  TempDir tmp;
  std::string main = tmp.write("proj/src/main.genome", "");
  std::string thorn = tmp.write("proj/src/lib/thorn.genome", "");
  std::string up = tmp.write("proj/shared.genome", "");
  tmp.write("inc/lib/thorn.genome", "");  // must not be found through -I
  SearchPaths p;
  p.include_dirs = {tmp.str("inc")};

  ImportResolution r = resolve_import(main, path_import("lib/thorn.genome"), p);
  CHECK(r.path == thorn);
  CHECK(r.tried == std::vector<std::string>{thorn});

  ImportResolution parent = resolve_import(main, path_import("../shared.genome"), p);
  CHECK(parent.path == up);  // canonical: no ".." left
  CHECK(parent.tried == std::vector<std::string>{up});

  fs::remove(thorn);
  ImportResolution missing = resolve_import(main, path_import("lib/thorn.genome"), p);
  CHECK(missing.path.empty());
  CHECK(missing.tried == std::vector<std::string>{thorn});  // never the -I copy
}

TEST_CASE("absolute string imports are taken as they are", "[imports]") {
  TempDir tmp;
  std::string main = tmp.write("a/main.genome", "");
  std::string abs = tmp.write("elsewhere/x.genome", "");
  ImportResolution r = resolve_import(main, path_import(abs), SearchPaths{});
  CHECK(r.path == abs);
  CHECK(r.tried == std::vector<std::string>{abs});
  ImportResolution gone = resolve_import(main, path_import(tmp.str("nope/x.genome")), SearchPaths{});
  CHECK(gone.path.empty());
  CHECK(gone.tried == std::vector<std::string>{tmp.str("nope/x.genome")});
}

TEST_CASE("a symlinked module resolves to its canonical path", "[imports]") {
  TempDir tmp;
  std::string real = tmp.write("real/m.genome", "");
  std::string main = tmp.write("p/main.genome", "");
  std::error_code ec;
  fs::create_symlink(real, tmp.path() / "p" / "m.genome", ec);
  if (ec) {
    WARN("cannot create a symlink here: " << ec.message());
    return;
  }
  ImportResolution r = resolve_import(main, module_import({"m"}), SearchPaths{});
  CHECK(r.path == real);
}

TEST_CASE("SearchPaths::split_path_list splits on ':' and drops empty entries", "[imports]") {
  using V = std::vector<std::string>;
  CHECK(SearchPaths::split_path_list("") == V{});
  CHECK(SearchPaths::split_path_list(":") == V{});
  CHECK(SearchPaths::split_path_list("::") == V{});
  CHECK(SearchPaths::split_path_list("/a") == V{"/a"});
  CHECK(SearchPaths::split_path_list("/a:/b") == V{"/a", "/b"});
  CHECK(SearchPaths::split_path_list(":/a::/b c:") == V{"/a", "/b c"});
  CHECK(SearchPaths::split_path_list("rel/dir:/abs") == V{"rel/dir", "/abs"});
}

TEST_CASE("import_binding_name: the alias, else the last module part, else the file stem", "[imports]") {
  CHECK(import_binding_name(module_import({"std", "segments"})) == "segments");
  CHECK(import_binding_name(module_import({"util"})) == "util");
  CHECK(import_binding_name(module_import({"std", "segments"}, "seg")) == "seg");
  CHECK(import_binding_name(path_import("lib/thorn.genome")) == "thorn");
  CHECK(import_binding_name(path_import("lib/thorn.genome", "t")) == "t");
  CHECK(import_binding_name(path_import("/abs/x.y.genome")) == "x.y");  // sema rejects it: not a name
  CHECK(import_binding_name(path_import("noext")) == "noext");
}
