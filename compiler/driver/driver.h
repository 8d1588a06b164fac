// The compiler pipeline as one object: read files, parse, check. It never
// prints and never exits; callers render its diagnostics.
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "ast/ast.h"
#include "model/model.h"
#include "parse/parse.h"
#include "sema/sema.h"
#include "support/diagnostics.h"

namespace sds {

struct DriverOptions {
  SearchPaths paths;
  ParseLimits limits;
  size_t max_file_bytes = 64u << 20;
};

class Driver : public FileLoader {
 public:
  explicit Driver(DriverOptions opt) : opt_(std::move(opt)), diags_(sm_) {}

  // Reads and parses one file; null (with diagnostics) on failure.
  const ast::File* parse(const std::string& path);
  // Parses and checks a genome and everything it imports.
  std::optional<model::Model> check(const std::string& path);

  // The same two entry points for a genome held in memory (an editor buffer,
  // a fuzzer's input). `path` names it in diagnostics and is where its
  // relative imports are resolved from; nothing is read at that path.
  const ast::File* parse_text(const std::string& path, std::string text);
  std::optional<model::Model> check_text(const std::string& path, std::string text);
  // Checks a file this driver parsed (so a caller can print its AST first);
  // check(path) is parse(path) followed by this.
  std::optional<model::Model> check_ast(const ast::File* f, const std::string& path);

  Diagnostics& diagnostics() { return diags_; }
  const SourceManager& sources() const { return sm_; }

  const ast::File* load(const std::string& path, SourceRange site) override;

 private:
  // Reads a file as text into the source manager; reports at `site` (or with
  // no position for a file named on the command line) when it cannot.
  std::optional<FileId> read(const std::string& path, SourceRange site);
  // Adds text to the source manager, reporting invalid UTF-8 and oversize text.
  std::optional<FileId> add_text(const std::string& path, std::string text, SourceRange site);
  // Parses a file already in the source manager; null after reporting why.
  const ast::File* parse_id(FileId id);

  DriverOptions opt_;
  SourceManager sm_;
  Diagnostics diags_;
  std::vector<std::unique_ptr<ast::File>> asts_;
};

}  // namespace sds
