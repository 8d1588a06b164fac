// Where an `import` finds its file: relative to the importing file, then -I
// directories, then SDS_PATH, then the installed standard library.
#pragma once
#include <string>
#include <vector>

#include "ast/ast.h"

namespace sds {

struct SearchPaths {
  std::vector<std::string> include_dirs;  // -I, in order
  std::vector<std::string> sds_path;      // SDS_PATH entries, in order
  std::vector<std::string> stdlib_dirs;   // directories holding std/
  // SDS_PATH split on ':' (empty entries dropped).
  static std::vector<std::string> split_path_list(const std::string& s);
};

struct ImportResolution {
  std::string path;                // canonical path of the file found; empty if none
  std::vector<std::string> tried;  // every candidate looked at, in order
};

// `import std.segments` looks for std/segments.genome; `import "x/y.genome"`
// is taken relative to the importing file (or as an absolute path).
ImportResolution resolve_import(const std::string& importing_file, const ast::Import& imp,
                                const SearchPaths& paths);

// The name an import binds: the alias, else the last part of the module name
// or the file's stem.
std::string import_binding_name(const ast::Import& imp);

}  // namespace sds
