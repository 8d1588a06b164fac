// Text form of the AST: one node a line, indented by depth, each with its range.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ast/ast.h"

namespace sds::ast {

std::string QualName::str() const {
  std::string s;
  for (size_t i = 0; i < parts.size(); ++i) s += (i ? "." : "") + parts[i];
  return s;
}

const char* to_string(BinOp op) {
  static const char* names[] = {"or", "and", "<", "<=", ">", ">=", "==", "!=", "+", "-", "*", "/", "^"};
  return names[static_cast<int>(op)];
}
const char* to_string(UnOp op) { return op == UnOp::Neg ? "-" : "not"; }
const char* to_string(ItemKind k) {
  static const char* names[] = {"import", "param", "protein", "tissue", "state", "field",
                                "gene", "module", "use", "world", "embryo"};
  return names[static_cast<int>(k)];
}
const char* to_string(ActionKind k) {
  static const char* names[] = {"produce", "consume", "grow", "divide", "die", "move", "become", "set"};
  return names[static_cast<int>(k)];
}
const char* to_string(DirKind k) {
  static const char* names[] = {"none", "along", "toward", "away from"};
  return names[static_cast<int>(k)];
}

// The shortest text that reads back as the same double, in plain decimal
// notation for everyday magnitudes (10, 2000, 0.001) and in exponent notation
// only for very large or very small ones (1e+21, 1e-07).
std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char buf[400];
  double a = std::fabs(v);
  auto res = (a == 0 || (a >= 1e-6 && a < 1e17)) ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                                                 : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

namespace {

std::string fmt_number(double v) { return format_number(v); }

// A string as it would be written in a genome (so the text form is unambiguous).
std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    if (c == '\t') { out += "\\t"; continue; }
    out += c;
  }
  return out + "\"";
}

class Printer {
 public:
  explicit Printer(std::ostringstream& os) : os_(os) {}

  // Indentation stops growing at kMaxIndent levels (deeper lines say their
  // depth): a legal 20,000-deep expression printed 885 MB of spaces.
  static constexpr int kMaxIndent = 64;
  void line(int depth, const std::string& text, const SourceRange& r) {
    os_ << std::string(static_cast<size_t>(std::min(depth, kMaxIndent)) * 2, ' ');
    if (depth > kMaxIndent) os_ << "[depth " << depth << "] ";
    os_ << text;
    if (r.begin.line > 0)
      os_ << " @" << r.begin.line << ':' << r.begin.col << '-' << r.end.line << ':' << r.end.col;
    os_ << '\n';
  }

  void expr(int d, const Expr& e, const std::string& label = "") {
    std::string pre = label.empty() ? "" : label + ": ";
    switch (e.kind) {
      case ExprKind::Number: line(d, pre + "number " + fmt_number(e.number), e.range); break;
      case ExprKind::Bool: line(d, pre + (e.boolean ? "bool true" : "bool false"), e.range); break;
      case ExprKind::String: line(d, pre + "string " + quote(e.text), e.range); break;
      case ExprKind::Name: line(d, pre + "name " + e.name.str(), e.range); break;
      case ExprKind::Is: line(d, pre + "is " + e.name.str(), e.range); break;
      case ExprKind::Member:
        line(d, pre + "member ." + e.text, e.range);
        expr(d + 1, *e.kids[0]);
        break;
      case ExprKind::Call:
        line(d, pre + "call " + e.text, e.range);
        for (const Arg& a : e.args) expr(d + 1, *a.value, a.name.empty() ? "" : "arg " + a.name);
        break;
      case ExprKind::Vec:
        line(d, pre + "vec", e.range);
        for (const auto& k : e.kids) expr(d + 1, *k);
        break;
      case ExprKind::Unary:
        line(d, pre + "unary " + to_string(e.unop), e.range);
        expr(d + 1, *e.kids[0]);
        break;
      case ExprKind::Binary:
        line(d, pre + "binary " + to_string(e.binop), e.range);
        expr(d + 1, *e.kids[0]);
        expr(d + 1, *e.kids[1]);
        break;
      case ExprKind::In:
        line(d, pre + "in", e.range);
        expr(d + 1, *e.kids[0]);
        expr(d + 1, *e.kids[1], "lo");
        expr(d + 1, *e.kids[2], "hi");
        break;
    }
  }

  void settings(int d, const std::vector<Setting>& ss) {
    for (const Setting& s : ss) {
      line(d, "setting " + s.key, s.range);
      expr(d + 1, *s.value);
    }
  }

  void action(int d, const Action& a) {
    std::string head = std::string("action ") + to_string(a.kind);
    if (!a.target.parts.empty()) head += " " + a.target.str();
    line(d, head, a.range);
    if (a.value) expr(d + 1, *a.value, "value");
    if (a.direction) expr(d + 1, *a.direction, to_string(a.dir));
    if (a.speed) expr(d + 1, *a.speed, "speed");
  }

  void item(int d, const Item& it) {
    switch (it.kind) {
      case ItemKind::Import: {
        const auto& i = as<Import>(it);
        std::string head = "import " + (i.is_path ? quote(i.path) : i.module.str());
        if (!i.alias.empty()) head += " as " + i.alias;
        line(d, head, it.range);
        break;
      }
      case ItemKind::Param: {
        const auto& p = as<Param>(it);
        line(d, "param " + p.name, it.range);
        expr(d + 1, *p.value, "value");
        if (p.lo) { expr(d + 1, *p.lo, "lo"); expr(d + 1, *p.hi, "hi"); }
        break;
      }
      case ItemKind::Protein:
        line(d, "protein " + it.name, it.range);
        settings(d + 1, as<Protein>(it).settings);
        break;
      case ItemKind::Tissue: {
        std::string head = "tissue";
        for (const auto& n : as<TissueDecl>(it).names) head += " " + n.name;
        line(d, head, it.range);
        break;
      }
      case ItemKind::State:
        line(d, "state " + it.name, it.range);
        expr(d + 1, *as<State>(it).value, "value");
        break;
      case ItemKind::Field:
        line(d, "field " + it.name, it.range);
        expr(d + 1, *as<Field>(it).value, "value");
        break;
      case ItemKind::Gene:
        line(d, "gene " + it.name, it.range);
        for (const GeneStmt& s : as<Gene>(it).stmts) {
          if (s.kind == GeneStmtKind::Action) { action(d + 1, s.action); continue; }
          line(d + 1, s.kind == GeneStmtKind::When ? "when" : "activity", s.range);
          expr(d + 2, *s.expr);
        }
        break;
      case ItemKind::Module: {
        const auto& m = as<Module>(it);
        line(d, "module " + m.name, it.range);
        for (const ModuleParam& p : m.params) {
          std::string head = "module-param " + p.name + (p.type.empty() ? "" : ": " + p.type);
          line(d + 1, head, p.name_range);
          if (p.default_value) expr(d + 2, *p.default_value, "default");
        }
        for (const auto& b : m.body) item(d + 1, *b);
        break;
      }
      case ItemKind::Use: {
        const auto& u = as<Use>(it);
        line(d, "use " + u.module.str() + " as " + u.name, it.range);
        for (const Arg& a : u.args) expr(d + 1, *a.value, a.name.empty() ? "arg" : "arg " + a.name);
        break;
      }
      case ItemKind::World:
        line(d, "world", it.range);
        settings(d + 1, as<World>(it).settings);
        break;
      case ItemKind::Embryo:
        line(d, "embryo", it.range);
        for (const EmbryoStmt& s : as<Embryo>(it).stmts) {
          switch (s.kind) {
            case EmbryoStmtKind::Assign: line(d + 1, s.key + " =", s.range); expr(d + 2, *s.value); break;
            case EmbryoStmtKind::Tissue: line(d + 1, "tissue " + s.target.str(), s.range); break;
            case EmbryoStmtKind::Set:
              line(d + 1, "set " + s.target.str(), s.range);
              expr(d + 2, *s.value, "value");
              break;
          }
          if (s.where) expr(d + 2, *s.where, "where");
        }
        break;
    }
  }

 private:
  std::ostringstream& os_;
};

void one_line(std::ostringstream& os, const Expr& e) {
  switch (e.kind) {
    case ExprKind::Number: os << fmt_number(e.number); break;
    case ExprKind::Bool: os << (e.boolean ? "true" : "false"); break;
    case ExprKind::String: os << quote(e.text); break;
    case ExprKind::Name: os << e.name.str(); break;
    case ExprKind::Is: os << "is " << e.name.str(); break;
    case ExprKind::Member: one_line(os, *e.kids[0]); os << '.' << e.text; break;
    case ExprKind::Call:
      os << e.text << '(';
      for (size_t i = 0; i < e.args.size(); ++i) {
        if (i) os << ", ";
        if (!e.args[i].name.empty()) os << e.args[i].name << " = ";
        one_line(os, *e.args[i].value);
      }
      os << ')';
      break;
    case ExprKind::Vec:
      os << '(';
      for (size_t i = 0; i < e.kids.size(); ++i) { if (i) os << ", "; one_line(os, *e.kids[i]); }
      os << ')';
      break;
    case ExprKind::Unary:
      os << '(' << to_string(e.unop) << (e.unop == UnOp::Not ? " " : "");
      one_line(os, *e.kids[0]);
      os << ')';
      break;
    case ExprKind::Binary:
      os << '(';
      one_line(os, *e.kids[0]);
      os << ' ' << to_string(e.binop) << ' ';
      one_line(os, *e.kids[1]);
      os << ')';
      break;
    case ExprKind::In:
      os << '(';
      one_line(os, *e.kids[0]);
      os << " in [";
      one_line(os, *e.kids[1]);
      os << ", ";
      one_line(os, *e.kids[2]);
      os << "])";
      break;
  }
}

}  // namespace

std::string print(const File& f, const SourceManager& sm) {
  std::ostringstream os;
  os << "file " << quote(sm.file(f.id).path) << '\n';
  Printer p(os);
  for (const auto& it : f.items) p.item(1, *it);
  return os.str();
}

std::string print(const Expr& e) {
  std::ostringstream os;
  one_line(os, e);
  return os.str();
}

}  // namespace sds::ast
