// The parser: genome text to our AST. The only code that sees ANTLR.
// Syntax errors go to Diagnostics; bad input never throws or crashes.
#pragma once
#include <memory>

#include "ast/ast.h"
#include "support/diagnostics.h"

namespace sds {

struct ParseLimits {
  int max_nesting = 256;        // brackets inside brackets
  size_t max_statement_tokens = 20000;
};

// Returns null when the file has syntax errors (they are all reported).
std::unique_ptr<ast::File> parse_file(FileId id, const SourceManager& sm, Diagnostics& diags,
                                      const ParseLimits& limits = {});

}  // namespace sds
