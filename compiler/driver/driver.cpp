#include "driver/driver.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace sds {

namespace {
std::string mib(uintmax_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }
}  // namespace

std::optional<FileId> Driver::read(const std::string& path, SourceRange site) {
  auto fail = [&](const std::string& why) -> std::optional<FileId> {
    diags_.error(site, "cannot read '" + path + "': " + why);
    return std::nullopt;
  };
  if (path.empty()) return fail("the file name is empty");
  if (path.find('\0') != std::string::npos) return fail("the file name contains a NUL byte");
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
    return fail(ec.message());
  if (!fs::exists(st)) return fail("no such file");
  if (fs::is_directory(st)) return fail("it is a directory, not a genome file");
  if (!fs::is_regular_file(st)) return fail("it is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::strerror(errno));
  // Read at most one byte past the limit: the size the file system reports is
  // not to be trusted (files under /proc report 0 and can be endless).
  const size_t limit = opt_.max_file_bytes;
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= limit) {
    in.read(chunk, static_cast<std::streamsize>(sizeof chunk));
    std::streamsize n = in.gcount();
    if (n > 0) text.append(chunk, static_cast<size_t>(n));
    if (!in) break;
  }
  if (in.bad()) return fail("read error");
  if (text.size() > limit) {
    uintmax_t size = fs::file_size(path, ec);
    std::string how = !ec && size > limit ? "the file is " + mib(size) : "the file is larger than that";
    return fail(how + "; genomes are limited to " + mib(limit));
  }
  return add_text(path, std::move(text), site);
}

std::optional<FileId> Driver::add_text(const std::string& path, std::string text, SourceRange site) {
  if (text.size() > opt_.max_file_bytes) {
    diags_.error(site, "cannot read '" + path + "': the text is " + mib(text.size()) + "; genomes are limited to " +
                           mib(opt_.max_file_bytes));
    return std::nullopt;
  }
  SourcePos bad;
  FileId id = sm_.add(path, std::move(text), &bad);
  if (bad.line > 0)
    diags_.error(SourceRange{id, bad, {bad.line, bad.col + 1}},
                 "invalid UTF-8 in the file (a genome is UTF-8 text)");
  return id;
}

const ast::File* Driver::parse_id(FileId id) {
  size_t before = diags_.error_count();
  auto f = parse_file(id, sm_, diags_, opt_.limits);
  if (!f || diags_.error_count() > before) return nullptr;
  asts_.push_back(std::move(f));
  return asts_.back().get();
}

const ast::File* Driver::parse(const std::string& path) {
  size_t before = diags_.error_count();
  std::optional<FileId> id = read(path, SourceRange{});
  if (!id) return nullptr;
  const ast::File* f = parse_id(*id);
  return f && diags_.error_count() == before ? f : nullptr;
}

const ast::File* Driver::parse_text(const std::string& path, std::string text) {
  size_t before = diags_.error_count();
  std::optional<FileId> id = add_text(path, std::move(text), SourceRange{});
  if (!id) return nullptr;
  const ast::File* f = parse_id(*id);
  return f && diags_.error_count() == before ? f : nullptr;
}

const ast::File* Driver::load(const std::string& path, SourceRange site) {
  size_t before = diags_.error_count();
  std::optional<FileId> id = read(path, site);
  if (!id) return nullptr;
  const ast::File* f = parse_id(*id);
  if (!f || diags_.error_count() > before) {
    if (diags_.error_count() == before) diags_.error(site, "the imported file '" + path + "' has errors");
    return nullptr;
  }
  return f;
}

std::optional<model::Model> Driver::check_ast(const ast::File* f, const std::string& path) {
  if (!f) return std::nullopt;
  SemaOptions so;
  so.paths = opt_.paths;
  model::Model m = analyze(*f, path, *this, so, diags_);
  if (diags_.has_errors()) return std::nullopt;
  return m;
}

std::optional<model::Model> Driver::check(const std::string& path) { return check_ast(parse(path), path); }

std::optional<model::Model> Driver::check_text(const std::string& path, std::string text) {
  return check_ast(parse_text(path, std::move(text)), path);
}

}  // namespace sds
