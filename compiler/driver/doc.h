// `sdsc doc`: a module's documentation, read from its source. Comments are not
// tokens (the lexer skips them), so they are read from the text around each
// declaration: the file's first comment block is its header, a comment block
// right above a declaration documents it, and a `//` comment at the end of a
// declaration's line (or of a module parameter's line) is its short description.
#pragma once
#include <string>
#include <vector>

#include "ast/ast.h"
#include "sema/imports.h"
#include "support/source.h"

namespace sds {

struct ModuleLookup {
  std::string path;                // the file found; empty if none
  std::vector<std::string> tried;  // candidates looked at, in order
};

// NAME as a path to a file (`stdlib/std/limb.genome`, `my.genome`), else as a
// dotted module name (`std.limb`) searched like an `import` written in a file
// in the current directory: there, then -I, SDS_PATH, the standard library.
ModuleLookup find_module(const std::string& name, const SearchPaths& paths);

// Every dotted module name importable through the search paths (and from the
// current directory), sorted: what a "did you mean" chooses from.
std::vector<std::string> available_modules(const SearchPaths& paths);

// The documentation of a parsed file as readable text; `title` heads it.
std::string render_doc(const ast::File& f, const SourceManager& sm, const std::string& title);

}  // namespace sds
