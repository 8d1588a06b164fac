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

  Diagnostics& diagnostics() { return diags_; }
  const SourceManager& sources() const { return sm_; }

  const ast::File* load(const std::string& path, SourceRange site) override;

 private:
  // Reads a file as text into the source manager; reports at `site` (or with
  // no position for a file named on the command line) when it cannot.
  std::optional<FileId> read(const std::string& path, SourceRange site);

  DriverOptions opt_;
  SourceManager sm_;
  Diagnostics diags_;
  std::vector<std::unique_ptr<ast::File>> asts_;
};

}  // namespace sds
