#include "driver/doc.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <system_error>

namespace fs = std::filesystem;

namespace sds {

ModuleLookup find_module(const std::string& name, const SearchPaths& paths) {
  ModuleLookup r;
  std::error_code ec;
  bool looks_like_path = name.find('/') != std::string::npos || fs::path(name).extension() == ".genome";
  if (looks_like_path || fs::is_regular_file(name, ec)) {
    r.tried.push_back(name);
    if (fs::is_regular_file(name, ec)) r.path = name;
    return r;
  }
  ast::Import imp;
  size_t b = 0;
  while (b <= name.size()) {
    size_t e = std::min(name.find('.', b), name.size());
    imp.module.parts.push_back(name.substr(b, e - b));
    b = e + 1;
  }
  for (const std::string& part : imp.module.parts)
    if (part.empty()) {
      r.tried.push_back(name);
      return r;
    }
  ImportResolution res = resolve_import((fs::current_path(ec) / "doc").string(), imp, paths);
  r.path = res.path;
  r.tried = res.tried;
  return r;
}

std::vector<std::string> available_modules(const SearchPaths& paths) {
  std::set<std::string> names;
  std::error_code ec;
  std::vector<std::string> roots = {"."};
  for (const auto* list : {&paths.include_dirs, &paths.sds_path, &paths.stdlib_dirs})
    roots.insert(roots.end(), list->begin(), list->end());
  for (const std::string& root : roots) {
    // Two levels deep is where modules live (std/limb.genome); deeper trees
    // (a build directory under the current one) are not walked.
    auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
    for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it.depth() >= 2) it.disable_recursion_pending();
      if (!it->is_regular_file(ec) || it->path().extension() != ".genome") continue;
      fs::path rel = it->path().lexically_relative(root);
      std::string dotted;
      for (const fs::path& part : rel.parent_path()) dotted += part.string() + ".";
      names.insert(dotted + rel.stem().string());
    }
    ec.clear();
  }
  return {names.begin(), names.end()};
}

namespace {

std::string trim(std::string_view s) {
  size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return "";
  size_t e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

// Byte offset of a 1-based code-point column in a line.
size_t byte_offset(std::string_view line, int32_t col) {
  size_t i = 0;
  for (int32_t c = 1; c < col && i < line.size(); ++c) {
    ++i;
    while (i < line.size() && (static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) ++i;
  }
  return i;
}

// Reads the comments around declarations of one file.
class Comments {
 public:
  explicit Comments(const SourceFile& f) : f_(f) {}

  int32_t lines() const { return static_cast<int32_t>(f_.line_starts.size()); }

  // Whether line n is a `//` comment line; its text (after `//` and one space) in *text.
  bool comment_line(int32_t n, std::string* text) const {
    std::string t = trim(f_.line(n));
    if (t.rfind("//", 0) != 0) return false;
    // Keep the comment's own indentation (aligned formulas, matrices): drop one space.
    std::string_view body = std::string_view(t).substr(2);
    if (!body.empty() && body[0] == ' ') body.remove_prefix(1);
    *text = std::string(body);
    return true;
  }

  // The comment block that ends on the line just above `line` (no blank line between).
  std::vector<std::string> above(int32_t line) const {
    std::vector<std::string> out;
    int32_t n = line - 1;
    std::string t;
    if (n >= 1 && trim(f_.line(n)).size() >= 2 && trim(f_.line(n)).substr(trim(f_.line(n)).size() - 2) == "*/") {
      int32_t e = n;
      while (n >= 1 && trim(f_.line(n)).rfind("/*", 0) != 0) --n;
      if (n < 1) return out;
      for (int32_t k = n; k <= e; ++k) {
        std::string s = trim(f_.line(k));
        if (k == n) s = trim(s.substr(2));
        if (k == e && s.size() >= 2) s = trim(s.substr(0, s.size() - 2));
        if (!s.empty() && s[0] == '*') s = trim(s.substr(1));
        out.push_back(s);
      }
      return out;
    }
    while (n >= 1 && comment_line(n, &t)) {
      out.push_back(t);
      --n;
    }
    std::reverse(out.begin(), out.end());
    return out;
  }

  // The `//` comment after `end` on its line, when only punctuation lies between.
  std::string trailing(SourcePos end) const {
    if (end.line < 1 || end.line > lines()) return "";
    std::string_view l = f_.line(end.line);
    size_t i = byte_offset(l, end.col);
    while (i < l.size() && std::string_view(" \t,;){").find(l[i]) != std::string_view::npos) ++i;
    if (l.substr(i, 2) != "//") return "";
    return trim(l.substr(i + 2));
  }

  // The header: the first comment block of the file, up to a blank line or code.
  std::vector<std::string> header(int32_t* last_line) const {
    std::vector<std::string> out;
    int32_t n = 1;
    while (n <= lines() && trim(f_.line(n)).empty()) ++n;
    std::string t;
    while (n <= lines() && comment_line(n, &t)) {
      out.push_back(t);
      *last_line = n++;
    }
    return out;
  }

  // The source text of a range on one logical line: whitespace runs collapsed,
  // `//` comments inside a multi-line range dropped.
  std::string text(SourceRange r) const {
    std::string out;
    for (int32_t n = r.begin.line; n <= r.end.line && n <= lines(); ++n) {
      std::string_view l = f_.line(n);
      size_t b = n == r.begin.line ? byte_offset(l, r.begin.col) : 0;
      size_t e = n == r.end.line ? byte_offset(l, r.end.col) : l.size();
      std::string_view part = l.substr(b, e > b ? e - b : 0);
      if (n != r.end.line) part = part.substr(0, std::min(part.size(), part.find("//")));
      if (!out.empty()) out += ' ';
      out += trim(part);
    }
    std::string collapsed;
    for (char c : out)
      if (!(c == ' ' && !collapsed.empty() && collapsed.back() == ' ')) collapsed += c == '\t' ? ' ' : c;
    return collapsed;
  }

 private:
  const SourceFile& f_;
};

class DocWriter {
 public:
  DocWriter(const Comments& c, std::ostringstream& os, int32_t header_end)
      : c_(c), os_(os), header_end_(header_end) {}

  void items(const std::vector<ast::ItemPtr>& items, int indent) {
    section(items, indent, ast::ItemKind::Import, "Imports");
    section(items, indent, ast::ItemKind::Param, "Parameters");
    section(items, indent, ast::ItemKind::Tissue, "Tissues");
    section(items, indent, ast::ItemKind::State, "States");
    section(items, indent, ast::ItemKind::Field, "Fields");
    section(items, indent, ast::ItemKind::Protein, "Proteins");
    section(items, indent, ast::ItemKind::Gene, "Genes");
    section(items, indent, ast::ItemKind::Use, "Module instances");
    section(items, indent, ast::ItemKind::Module, "Modules");
    section(items, indent, ast::ItemKind::World, "World");
    section(items, indent, ast::ItemKind::Embryo, "Embryo");
  }

 private:
  void section(const std::vector<ast::ItemPtr>& items, int indent, ast::ItemKind kind, const char* title) {
    bool first = true;
    for (const auto& it : items) {
      if (it->kind != kind) continue;
      if (first) os_ << pad(indent) << title << ":\n";
      first = false;
      item(*it, indent + 2);
    }
    if (!first && indent == 0) os_ << '\n';
  }

  static std::string pad(int n) { return std::string(static_cast<size_t>(n), ' '); }

  // One entry: its line, then its trailing comment and the block above it.
  void entry(int indent, const std::string& line, const std::string& trailing, const std::vector<std::string>& doc) {
    // A short line keeps its description beside it; a long one (a gene) above its doc block.
    os_ << pad(indent) << line;
    bool beside = !trailing.empty() && line.size() <= 40;
    if (beside) os_ << std::string(36 - std::min<size_t>(line.size(), 34), ' ') << trailing;
    os_ << '\n';
    if (!trailing.empty() && !beside) os_ << pad(indent + 4) << trailing << '\n';
    for (const std::string& d : doc) os_ << (d.empty() ? "" : pad(indent + 4)) << d << '\n';
  }

  std::vector<std::string> doc_above(const ast::Item& it) const {
    if (it.range.begin.line <= header_end_ + 1 && header_end_ > 0) return {};  // the header is not an item's doc
    return c_.above(it.range.begin.line);
  }

  std::string settings(const std::vector<ast::Setting>& ss) const {
    std::string s;
    for (const ast::Setting& st : ss) s += (s.empty() ? "" : ", ") + st.key + " = " + c_.text(st.value->range);
    return s;
  }

  std::string action(const ast::Action& a) const {
    std::string s = ast::to_string(a.kind);
    if (!a.target.parts.empty()) s += " " + a.target.str();
    if (a.kind == ast::ActionKind::Set && a.value) return s + " = " + c_.text(a.value->range);
    if (a.value) s += " " + c_.text(a.value->range);
    if (a.dir != ast::DirKind::None && a.direction)
      s += std::string(" ") + ast::to_string(a.dir) + " " + c_.text(a.direction->range);
    if (a.speed) s += " speed " + c_.text(a.speed->range);
    return s;
  }

  void item(const ast::Item& it, int indent) {
    std::string trailing = c_.trailing(it.range.end);
    switch (it.kind) {
      case ast::ItemKind::Import: {
        const auto& imp = ast::as<ast::Import>(it);
        std::string line = imp.is_path ? "\"" + imp.path + "\"" : imp.module.str();
        if (!imp.alias.empty()) line += " as " + imp.alias;
        entry(indent, line, trailing, doc_above(it));
        break;
      }
      case ast::ItemKind::Param: {
        const auto& p = ast::as<ast::Param>(it);
        std::string line = p.name + " = " + c_.text(p.value->range);
        if (p.lo && p.hi) line += " in [" + c_.text(p.lo->range) + ", " + c_.text(p.hi->range) + "]";
        entry(indent, line, trailing, doc_above(it));
        break;
      }
      case ast::ItemKind::Protein: {
        const auto& p = ast::as<ast::Protein>(it);
        entry(indent, p.name + " { " + settings(p.settings) + " }", trailing, doc_above(it));
        break;
      }
      case ast::ItemKind::Tissue: {
        std::string line;
        for (const auto& n : ast::as<ast::TissueDecl>(it).names) line += (line.empty() ? "" : ", ") + n.name;
        entry(indent, line, trailing, doc_above(it));
        break;
      }
      case ast::ItemKind::State:
        entry(indent, it.name + " = " + c_.text(ast::as<ast::State>(it).value->range), trailing, doc_above(it));
        break;
      case ast::ItemKind::Field:
        entry(indent, it.name + " = " + c_.text(ast::as<ast::Field>(it).value->range), trailing, doc_above(it));
        break;
      case ast::ItemKind::Gene: gene(ast::as<ast::Gene>(it), indent); break;
      case ast::ItemKind::Use: {
        const auto& u = ast::as<ast::Use>(it);
        std::string args;
        for (const ast::Arg& a : u.args) args += (args.empty() ? "" : ", ") + (a.name.empty() ? "" : a.name + " = ") + c_.text(a.value->range);
        entry(indent, u.name + ": " + u.module.str() + "(" + args + ")", trailing, doc_above(it));
        break;
      }
      case ast::ItemKind::Module: module(ast::as<ast::Module>(it), indent); break;
      case ast::ItemKind::World:
        entry(indent, settings(ast::as<ast::World>(it).settings), "", {});
        break;
      case ast::ItemKind::Embryo:
        for (const ast::EmbryoStmt& s : ast::as<ast::Embryo>(it).stmts) {
          std::string line = s.kind == ast::EmbryoStmtKind::Assign ? s.key + " = " + c_.text(s.value->range)
                             : s.kind == ast::EmbryoStmtKind::Tissue ? "tissue " + s.target.str()
                                                                     : "set " + s.target.str() + " = " + c_.text(s.value->range);
          if (s.where) line += " where " + c_.text(s.where->range);
          entry(indent, line, c_.trailing(s.range.end), {});
        }
        break;
    }
  }

  void gene(const ast::Gene& g, int indent) {
    std::string line = g.name + ":";
    for (const ast::GeneStmt& s : g.stmts) {
      if (s.kind == ast::GeneStmtKind::When) line += " when " + c_.text(s.expr->range) + ";";
      else if (s.kind == ast::GeneStmtKind::Activity) line += " activity " + c_.text(s.expr->range) + ";";
      else line += " " + action(s.action) + ";";
    }
    // A gene's description may sit at the end of its first line (`gene g {  // ...`).
    std::string trailing = c_.trailing(g.range.end);
    if (trailing.empty()) trailing = c_.trailing({g.name_range.end.line, g.name_range.end.col});
    entry(indent, line, trailing, doc_above(g));
  }

  void module(const ast::Module& m, int indent) {
    std::string sig;
    for (const ast::ModuleParam& p : m.params) sig += (sig.empty() ? "" : ", ") + param_text(p);
    entry(indent, m.name + "(" + sig + ")", c_.trailing(m.name_range.end), doc_above(m));
    if (!m.params.empty()) {
      os_ << pad(indent + 2) << "Parameters:\n";
      for (const ast::ModuleParam& p : m.params) {
        SourcePos end = p.default_value ? p.default_value->range.end : p.type.empty() ? p.name_range.end : p.type_range.end;
        entry(indent + 4, param_text(p), c_.trailing(end), {});
      }
    }
    items(m.body, indent + 2);
  }

  std::string param_text(const ast::ModuleParam& p) const {
    std::string s = p.name;
    if (!p.type.empty()) s += ": " + p.type;
    if (p.default_value) s += " = " + c_.text(p.default_value->range);
    return s;
  }

  const Comments& c_;
  std::ostringstream& os_;
  int32_t header_end_;
};

}  // namespace

std::string render_doc(const ast::File& f, const SourceManager& sm, const std::string& title) {
  Comments c(sm.file(f.id));
  std::ostringstream os;
  os << title << "\n\n";
  int32_t header_end = 0;
  std::vector<std::string> header = c.header(&header_end);
  // A comment block touching the first declaration documents it, unless it
  // starts the file (then it is the header, and the declaration has none).
  for (const std::string& h : header) os << (h.empty() ? "" : "  ") << h << '\n';
  if (!header.empty()) os << '\n';
  DocWriter(c, os, header_end).items(f.items, 0);
  std::string s = os.str();
  while (s.size() >= 2 && s[s.size() - 1] == '\n' && s[s.size() - 2] == '\n') s.pop_back();
  return s;
}

}  // namespace sds
