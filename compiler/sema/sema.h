// Semantic analysis: resolves names across imports and module instances,
// checks types, arity and every static rule of the spec, and produces the
// checked model. Every error found is reported; none stops the analysis.
#pragma once
#include <string>

#include "ast/ast.h"
#include "model/model.h"
#include "sema/imports.h"
#include "support/diagnostics.h"

namespace sds {

// Supplies parsed files to sema; the driver implements it (reading + parsing).
class FileLoader {
 public:
  virtual ~FileLoader() = default;
  // Returns the AST of the file at `path` (canonical), or null after reporting
  // why not (unreadable, syntax errors) at `site`.
  virtual const ast::File* load(const std::string& path, SourceRange site) = 0;
};

struct SemaOptions {
  SearchPaths paths;
};

// Checks `main` (already parsed, named `main_path`) and everything it imports.
model::Model analyze(const ast::File& main, const std::string& main_path, FileLoader& loader,
                     const SemaOptions& opt, Diagnostics& diags);

}  // namespace sds
