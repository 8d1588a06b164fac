#include "driver/driver.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace sds {

std::optional<FileId> Driver::read(const std::string& path, SourceRange site) {
  auto fail = [&](const std::string& why) -> std::optional<FileId> {
    diags_.error(site, "cannot read '" + path + "': " + why);
    return std::nullopt;
  };
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return fail("no such file");
  if (fs::is_directory(st)) return fail("it is a directory, not a genome file");
  if (!fs::is_regular_file(st)) return fail("it is not a regular file");
  uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > opt_.max_file_bytes)
    return fail("the file is " + std::to_string(size >> 20) + " MiB; genomes are limited to " +
                std::to_string(opt_.max_file_bytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) return fail("read error");
  SourcePos bad;
  FileId id = sm_.add(path, buf.str(), &bad);
  if (bad.line > 0)
    diags_.error(SourceRange{id, bad, {bad.line, bad.col + 1}},
                 "invalid UTF-8 in the file (a genome is UTF-8 text)");
  return id;
}

const ast::File* Driver::parse(const std::string& path) {
  size_t before = diags_.error_count();
  std::optional<FileId> id = read(path, SourceRange{});
  if (!id) return nullptr;
  auto f = parse_file(*id, sm_, diags_, opt_.limits);
  if (!f || diags_.error_count() > before) return nullptr;
  asts_.push_back(std::move(f));
  return asts_.back().get();
}

const ast::File* Driver::load(const std::string& path, SourceRange site) {
  size_t before = diags_.error_count();
  std::optional<FileId> id = read(path, site);
  if (!id) return nullptr;
  auto f = parse_file(*id, sm_, diags_, opt_.limits);
  if (!f || diags_.error_count() > before) {
    if (diags_.error_count() == before) diags_.error(site, "the imported file '" + path + "' has errors");
    return nullptr;
  }
  asts_.push_back(std::move(f));
  return asts_.back().get();
}

std::optional<model::Model> Driver::check(const std::string& path) {
  const ast::File* f = parse(path);
  if (!f) return std::nullopt;
  SemaOptions so;
  so.paths = opt_.paths;
  model::Model m = analyze(*f, path, *this, so, diags_);
  if (diags_.has_errors()) return std::nullopt;
  return m;
}

}  // namespace sds
