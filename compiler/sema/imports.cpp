#include "sema/imports.h"

#include <filesystem>
#include <system_error>

namespace fs = std::filesystem;

namespace sds {

std::vector<std::string> SearchPaths::split_path_list(const std::string& s) {
  std::vector<std::string> out;
  size_t b = 0;
  while (b <= s.size()) {
    size_t e = s.find(':', b);
    if (e == std::string::npos) e = s.size();
    if (e > b) out.push_back(s.substr(b, e - b));
    b = e + 1;
  }
  return out;
}

namespace {
bool is_regular(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
std::string canonical_path(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return (ec ? p.lexically_normal() : c).string();
}
}  // namespace

ImportResolution resolve_import(const std::string& importing_file, const ast::Import& imp,
                                const SearchPaths& paths) {
  ImportResolution r;
  fs::path base = fs::path(importing_file).parent_path();
  auto attempt = [&](const fs::path& p) {
    r.tried.push_back(p.lexically_normal().string());
    if (is_regular(p)) {
      r.path = canonical_path(p);
      return true;
    }
    return false;
  };
  if (imp.is_path) {
    fs::path p(imp.path);
    attempt(p.is_absolute() ? p : base / p);
    return r;
  }
  fs::path rel;
  for (const std::string& part : imp.module.parts) rel /= part;
  rel += ".genome";
  if (attempt(base / rel)) return r;
  for (const auto* list : {&paths.include_dirs, &paths.sds_path, &paths.stdlib_dirs})
    for (const std::string& dir : *list)
      if (attempt(fs::path(dir) / rel)) return r;
  return r;
}

std::string import_binding_name(const ast::Import& imp) {
  if (!imp.alias.empty()) return imp.alias;
  if (!imp.is_path) return imp.module.parts.back();
  return fs::path(imp.path).stem().string();
}

}  // namespace sds
