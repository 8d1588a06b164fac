#include "parse/parse.h"

#include <antlr4-runtime.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <set>

#include "GenomeLexer.h"
#include "GenomeParser.h"

namespace sds {
namespace {

using G = GenomeParser;

struct StopParsing {};  // thrown when diagnostics are saturated

// Converts ANTLR's 0-based columns to our 1-based ones, once, here.
SourceRange token_range(FileId f, const antlr4::Token* t) {
  SourceRange r;
  r.file = f;
  if (!t) return r;
  r.begin = {static_cast<int32_t>(t->getLine()), static_cast<int32_t>(t->getCharPositionInLine()) + 1};
  // Every token but an unterminated comment lies on one line, and ANTLR's
  // indices count code points: the length is stop - start + 1, no text copy.
  if (t->getType() != GenomeLexer::UNTERMINATED_COMMENT) {
    int32_t len = t->getType() == antlr4::Token::EOF || t->getStopIndex() < t->getStartIndex()
                      ? 0 : static_cast<int32_t>(t->getStopIndex() - t->getStartIndex() + 1);
    r.end = {r.begin.line, r.begin.col + len};
    return r;
  }
  std::string text = t->getText();
  int32_t line = r.begin.line, col = r.begin.col;
  for (size_t i = 0; i < text.size();) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') { ++line; col = 1; ++i; continue; }
    size_t n = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
    ++col;
    i += n;
  }
  r.end = {line, col};
  return r;
}

std::string describe(const antlr4::Token* t) {
  if (!t || t->getType() == antlr4::Token::EOF) return "end of file";
  std::string s = t->getText();
  if (s.size() > 40) s = s.substr(0, 40) + "...";
  return "'" + s + "'";
}

// What the parser expected, in the words users know: "a name", not ID; the
// dozen tokens that can start an expression are "an expression".
std::string expected_text(const antlr4::misc::IntervalSet& set, const antlr4::dfa::Vocabulary& vocab) {
  static const size_t expr_start[] = {GenomeLexer::NUMBER, GenomeLexer::ID, GenomeLexer::STRING,
                                      GenomeLexer::TRUE, GenomeLexer::FALSE, GenomeLexer::NOT,
                                      GenomeLexer::IS};
  bool expression = set.contains(size_t{GenomeLexer::NUMBER}) && set.contains(size_t{GenomeLexer::ID}) &&
                    set.contains(size_t{GenomeLexer::NOT});
  std::vector<std::string> items;
  for (size_t t : set.toList()) {
    if (expression && (std::find(std::begin(expr_start), std::end(expr_start), t) != std::end(expr_start) ||
                       vocab.getLiteralName(t) == "'('" || vocab.getLiteralName(t) == "'-'"))
      continue;
    if (t == antlr4::Token::EOF) items.push_back("end of file");
    else if (t == GenomeLexer::ID) items.push_back("a name");
    else if (t == GenomeLexer::NUMBER) items.push_back("a number");
    else if (t == GenomeLexer::STRING) items.push_back("a string");
    else if (!vocab.getLiteralName(t).empty()) items.push_back(vocab.getLiteralName(t));
    else items.push_back(vocab.getDisplayName(t));
  }
  if (expression) items.push_back("an expression");
  std::string s;
  for (size_t i = 0; i < items.size(); ++i)
    s += (i == 0 ? "" : i + 1 == items.size() ? " or " : ", ") + items[i];
  if (items.size() > 2) s = "one of " + s;
  return s;
}

class ErrorListener : public antlr4::BaseErrorListener {
 public:
  ErrorListener(FileId f, Diagnostics& d, std::set<size_t> quiet_lines)
      : file_(f), diags_(d), quiet_lines_(std::move(quiet_lines)) {}
  void syntaxError(antlr4::Recognizer* rec, antlr4::Token* bad, size_t line, size_t col,
                   const std::string& msg, std::exception_ptr) override {
    SourceRange r = bad ? token_range(file_, bad)
                        : SourceRange{file_, {static_cast<int32_t>(line), static_cast<int32_t>(col) + 1},
                                      {static_cast<int32_t>(line), static_cast<int32_t>(col) + 2}};
    std::string text;
    auto* parser = dynamic_cast<antlr4::Parser*>(rec);
    if (parser && bad) {
      std::string expected;
      try {
        expected = expected_text(parser->getExpectedTokens(), parser->getVocabulary());
      } catch (...) {
      }
      bool missing = msg.rfind("missing ", 0) == 0;
      if (missing && !expected.empty()) text = "missing " + expected + " before " + describe(bad);
      else if (missing) text = msg.substr(0, msg.find(" at ")) + " before " + describe(bad);
      else text = "unexpected " + describe(bad);
      if (!expected.empty() && expected.size() < 160 && !missing) text += "; expected " + expected;
      std::string lit = bad->getType() == antlr4::Token::EOF ? "" : parser->getVocabulary().getLiteralName(bad->getType());
      bool keyword = lit.size() > 2 && std::isalpha(static_cast<unsigned char>(lit[1]));
      bool wants_name = false;
      try {
        wants_name = parser->getExpectedTokens().contains(size_t{GenomeLexer::ID});
      } catch (...) {
      }
      if (!missing && keyword && wants_name)
        text = "'" + bad->getText() + "' is a keyword and cannot be used as a name";
      // A statement left open at the end of a line (typically a forgotten ';')
      // is reported where the ';' should go, not at the next line's first word.
      const antlr4::Token* prev = nullptr;
      if (bad->getTokenIndex() != INVALID_INDEX && bad->getTokenIndex() > 0)
        prev = parser->getTokenStream()->get(bad->getTokenIndex() - 1);
      bool wants_semi = false;
      try {
        const antlr4::dfa::Vocabulary& v = parser->getVocabulary();
        for (size_t t = 1; t <= v.getMaxTokenType(); ++t)
          if (v.getLiteralName(t) == "';'") wants_semi = parser->getExpectedTokens().contains(t);
      } catch (...) {
      }
      if (prev && wants_semi) {
        SourceRange pr = token_range(file_, prev);
        if (pr.end.line < r.begin.line) {
          r = SourceRange{file_, pr.end, {pr.end.line, pr.end.col + 1}};
          text = (missing ? "missing " + expected : "expected " + expected) + " after " + describe(prev);
        }
      }
    } else {
      text = msg;
    }
    for (size_t p; (p = text.find("<EOF>")) != std::string::npos;) text.replace(p, 5, "end of file");
    if (quiet_lines_.count(static_cast<size_t>(r.begin.line))) return;
    diags_.error(r, "syntax error: " + text);
    if (diags_.saturated()) throw StopParsing{};
  }

 private:
  FileId file_;
  Diagnostics& diags_;
  std::set<size_t> quiet_lines_;  // a lexical error there already explains any syntax error
};

struct TokenCheck {
  bool ok = true;
  bool limit_hit = false;          // nesting or statement length: do not parse at all
  std::vector<bool> drop;          // tokens the parser must not see (already reported)
  std::set<size_t> quiet_lines;    // lines with an unterminated string or a bad character:
                                   // a syntax error there is most likely its consequence
};

// Rejects what would make the recursive-descent parser recurse without bound,
// and reports lexical errors once each; the parser never sees bad tokens.
TokenCheck check_tokens(FileId f, std::vector<std::unique_ptr<antlr4::Token>>& toks, Diagnostics& diags,
                        const ParseLimits& lim) {
  TokenCheck res;
  res.drop.assign(toks.size(), false);
  bool& ok = res.ok;
  int depth = 0;
  size_t stmt_tokens = 0;
  bool depth_reported = false, length_reported = false;
  size_t last_bad = SIZE_MAX;
  for (size_t i = 0; i < toks.size(); ++i) {
    const antlr4::Token* t = toks[i].get();
    size_t type = t->getType();
    if (type == GenomeLexer::BAD_CHAR) {
      if (last_bad != i - 1 || i == 0) {
        std::string s = t->getText();
        unsigned char c = s.empty() ? 0 : static_cast<unsigned char>(s[0]);
        std::string shown = (c < 0x20 || c == 0x7F) ? "\\x" + std::string(1, "0123456789abcdef"[c >> 4]) +
                                                          std::string(1, "0123456789abcdef"[c & 15])
                                                    : s;
        // Inside a name (Bicoïd)? Then say what a name may hold.
        auto touches_name = [&](size_t k, bool before) {
          if (k >= toks.size() || toks[k]->getType() != GenomeLexer::ID) return false;
          return before ? toks[k]->getStopIndex() + 1 == t->getStartIndex()
                        : t->getStopIndex() + 1 == toks[k]->getStartIndex();
        };
        bool in_name = (i > 0 && touches_name(i - 1, true)) || touches_name(i + 1, false);
        std::string hint = c >= 0x80 && in_name ? " (names use only the ASCII letters, digits and '_')" : "";
        diags.error(token_range(f, t), "unexpected character '" + shown + "'" + hint);
      }
      last_bad = i;
      ok = false;
      res.drop[i] = true;
      res.quiet_lines.insert(t->getLine());
      continue;
    }
    if (type == GenomeLexer::UNTERMINATED_STRING) {
      diags.error(token_range(f, t), "unterminated string (a string ends with '\"' on the same line)");
      res.quiet_lines.insert(t->getLine());
      ok = false;
      continue;
    }
    if (type == GenomeLexer::UNTERMINATED_COMMENT) {
      SourceRange r = token_range(f, t);
      r.end = {r.begin.line, r.begin.col + 2};
      diags.error(r, "unterminated comment ('/*' without '*/')");
      ok = false;
      res.drop[i] = true;
      continue;
    }
    // `1e`, `1.2.3`, `2x`: a number run into letters or another number lexes
    // as several tokens; say what it is, once, and let the parser see a number.
    if (type == GenomeLexer::NUMBER && i + 1 < toks.size()) {
      size_t j = i;
      auto glued = [&](size_t k) {
        const antlr4::Token* n = toks[k + 1].get();
        return (n->getType() == GenomeLexer::NUMBER || n->getType() == GenomeLexer::ID) &&
               n->getStartIndex() == toks[k]->getStopIndex() + 1;
      };
      while (j + 1 < toks.size() && glued(j)) ++j;
      if (j > i) {
        SourceRange r = token_range(f, t);
        r.end = token_range(f, toks[j].get()).end;
        std::string all;
        for (size_t k = i; k <= j; ++k) all += toks[k]->getText();
        std::string hint = all.find_first_of("eE") != std::string::npos && all.find_first_of("eE") + 1 == all.size()
                               ? " (an exponent needs digits, e.g. 1e-3)" : "";
        diags.error(r, "malformed number '" + all + "'" + hint);
        for (size_t k = i + 1; k <= j; ++k) res.drop[k] = true;
        ok = false;
        i = j;
        continue;
      }
    }
    std::string text = type == antlr4::Token::EOF ? "" : t->getText();
    if (text == "(" || text == "[" || text == "{") {
      if (++depth > lim.max_nesting && !depth_reported) {
        diags.error(token_range(f, t), "brackets nested too deeply (more than " +
                                           std::to_string(lim.max_nesting) + " levels)");
        depth_reported = true;
        ok = false;
        res.limit_hit = true;
      }
    } else if (text == ")" || text == "]" || text == "}") {
      depth = std::max(0, depth - 1);
    }
    if (text == ";" || text == "{" || text == "}") {
      stmt_tokens = 0;
    } else if (++stmt_tokens > lim.max_statement_tokens && !length_reported) {
      diags.error(token_range(f, t), "statement too long (more than " +
                                         std::to_string(lim.max_statement_tokens) + " tokens)");
      length_reported = true;
      ok = false;
      res.limit_hit = true;
    }
    if (diags.saturated()) {
      res.ok = false;
      res.limit_hit = true;
      return res;
    }
  }
  return res;
}

// The end of input, placed just after the last real token, so "unexpected end
// of file" points where the missing text would go (not at a trailing blank line).
std::unique_ptr<antlr4::Token> eof_token(const std::vector<std::unique_ptr<antlr4::Token>>& toks) {
  auto eof = std::make_unique<antlr4::CommonToken>(antlr4::Token::EOF);
  eof->setText("<EOF>");
  if (toks.empty()) {
    eof->setLine(1);
    eof->setCharPositionInLine(0);
    return eof;
  }
  SourceRange last = token_range(kNoFile, toks.back().get());
  eof->setLine(static_cast<size_t>(last.end.line));
  eof->setCharPositionInLine(static_cast<size_t>(last.end.col - 1));
  eof->setStartIndex(toks.back()->getStopIndex() + 1);
  eof->setStopIndex(toks.back()->getStopIndex());
  eof->setTokenIndex(toks.size());
  return eof;
}

// Builds our AST from a parse tree that had no syntax errors.
class Builder {
 public:
  explicit Builder(FileId f) : f_(f) {}

  SourceRange range(antlr4::ParserRuleContext* c) const {
    SourceRange b = token_range(f_, c->getStart());
    SourceRange e = token_range(f_, c->getStop());
    return SourceRange{f_, b.begin, e.end};
  }
  SourceRange range(antlr4::tree::TerminalNode* n) const { return token_range(f_, n->getSymbol()); }

  std::unique_ptr<ast::File> file(G::FileContext* c) {
    auto out = std::make_unique<ast::File>();
    out->id = f_;
    for (auto* it : c->item()) out->items.push_back(item(it));
    return out;
  }

  ast::ItemPtr item(G::ItemContext* c) {
    if (auto* x = c->importDecl()) return import(x);
    if (auto* x = c->paramDecl()) return param(x);
    if (auto* x = c->proteinDecl()) {
      auto p = named<ast::Protein>(x, x->ID());
      for (auto* s : x->setting()) p->settings.push_back(setting(s));
      return p;
    }
    if (auto* x = c->tissueDecl()) {
      auto t = std::make_unique<ast::TissueDecl>();
      t->range = range(x);
      for (auto* id : x->ID()) t->names.push_back({id->getText(), range(id)});
      t->name = t->names.front().name;
      t->name_range = t->names.front().range;
      return t;
    }
    if (auto* x = c->stateDecl()) {
      auto s = named<ast::State>(x, x->ID());
      s->value = expr(x->expr());
      return s;
    }
    if (auto* x = c->fieldDecl()) {
      auto s = named<ast::Field>(x, x->ID());
      s->value = expr(x->expr());
      return s;
    }
    if (auto* x = c->geneDecl()) return gene(x);
    if (auto* x = c->moduleDecl()) return module(x);
    if (auto* x = c->useDecl()) {
      auto u = named<ast::Use>(x, x->ID());
      u->module = qual(x->qualName());
      for (auto* a : x->arg()) u->args.push_back(arg(a));
      return u;
    }
    if (auto* x = c->worldDecl()) {
      auto w = std::make_unique<ast::World>();
      w->range = range(x);
      w->name_range = range(x->WORLD());
      for (auto* s : x->setting()) w->settings.push_back(setting(s));
      return w;
    }
    auto* x = c->embryoDecl();
    auto e = std::make_unique<ast::Embryo>();
    e->range = range(x);
    e->name_range = range(x->EMBRYO());
    for (auto* s : x->embryoStmt()) e->stmts.push_back(embryo_stmt(s));
    return e;
  }

  template <class T, class Ctx>
  std::unique_ptr<T> named(Ctx* c, antlr4::tree::TerminalNode* id) {
    auto t = std::make_unique<T>();
    t->range = range(c);
    t->name = id->getText();
    t->name_range = range(id);
    return t;
  }

  ast::ItemPtr import(G::ImportDeclContext* c) {
    auto i = std::make_unique<ast::Import>();
    i->range = range(c);
    if (c->STRING()) {
      i->is_path = true;
      i->path = unquote(c->STRING()->getText());
      i->path_range = range(c->STRING());
    } else {
      i->module = qual(c->qualName());
    }
    if (c->ID()) {
      i->alias = c->ID()->getText();
      i->alias_range = range(c->ID());
    }
    return i;
  }

  ast::ItemPtr param(G::ParamDeclContext* c) {
    auto p = named<ast::Param>(c, c->ID());
    p->value = expr(c->expr());
    // `param p = v in [lo, hi];` arrives as an `in` expression: split it
    // (but not `param p = (v in [lo, hi]);`, a bool; parentheses leave no node).
    if (p->value->kind == ast::ExprKind::In && dynamic_cast<G::InExprContext*>(c->expr())) {
      ast::ExprPtr in = std::move(p->value);
      p->value = std::move(in->kids[0]);
      p->lo = std::move(in->kids[1]);
      p->hi = std::move(in->kids[2]);
    }
    return p;
  }

  ast::Setting setting(G::SettingContext* c) {
    ast::Setting s;
    s.key = c->ID()->getText();
    s.key_range = range(c->ID());
    s.range = range(c);
    s.value = expr(c->expr());
    return s;
  }

  ast::ItemPtr gene(G::GeneDeclContext* c) {
    auto g = named<ast::Gene>(c, c->ID());
    for (auto* s : c->geneStmt()) {
      ast::GeneStmt st;
      st.range = range(s);
      if (auto* w = dynamic_cast<G::WhenStmtContext*>(s)) {
        st.kind = ast::GeneStmtKind::When;
        st.expr = expr(w->expr());
      } else if (auto* a = dynamic_cast<G::ActivityStmtContext*>(s)) {
        st.kind = ast::GeneStmtKind::Activity;
        st.expr = expr(a->expr());
      } else {
        st.kind = ast::GeneStmtKind::Action;
        st.action = action(static_cast<G::ActionStmtContext*>(s)->action());
      }
      g->stmts.push_back(std::move(st));
    }
    return g;
  }

  void direction(G::DirectionContext* d, ast::Action& a) {
    if (!d) return;
    a.dir = d->ALONG() ? ast::DirKind::Along : d->TOWARD() ? ast::DirKind::Toward : ast::DirKind::AwayFrom;
    a.direction = expr(d->expr());
  }

  ast::Action action(G::ActionContext* c) {
    ast::Action a;
    a.range = range(c);
    if (auto* x = dynamic_cast<G::ProduceActionContext*>(c)) {
      a.kind = ast::ActionKind::Produce;
      a.target = qual(x->qualName());
      a.value = expr(x->expr());
    } else if (auto* x = dynamic_cast<G::ConsumeActionContext*>(c)) {
      a.kind = ast::ActionKind::Consume;
      a.target = qual(x->qualName());
      a.value = expr(x->expr());
    } else if (auto* x = dynamic_cast<G::GrowActionContext*>(c)) {
      a.kind = ast::ActionKind::Grow;
      a.value = expr(x->expr());
    } else if (auto* x = dynamic_cast<G::DivideActionContext*>(c)) {
      a.kind = ast::ActionKind::Divide;
      direction(x->direction(), a);
    } else if (dynamic_cast<G::DieActionContext*>(c)) {
      a.kind = ast::ActionKind::Die;
    } else if (auto* x = dynamic_cast<G::MoveActionContext*>(c)) {
      a.kind = ast::ActionKind::Move;
      direction(x->direction(), a);
      if (x->expr()) a.speed = expr(x->expr());
    } else if (auto* x = dynamic_cast<G::BecomeActionContext*>(c)) {
      a.kind = ast::ActionKind::Become;
      a.target = qual(x->qualName());
    } else {
      auto* s = static_cast<G::SetActionContext*>(c);
      a.kind = ast::ActionKind::Set;
      a.target = qual(s->qualName());
      a.value = expr(s->expr());
    }
    return a;
  }

  ast::ItemPtr module(G::ModuleDeclContext* c) {
    auto m = named<ast::Module>(c, c->ID());
    for (auto* p : c->moduleParam()) {
      ast::ModuleParam mp;
      if (auto* t = dynamic_cast<G::TypedParamContext*>(p)) {
        mp.name = t->ID()->getText();
        mp.name_range = range(t->ID());
        mp.type = t->paramKind()->getText();
        mp.type_range = range(t->paramKind());
        if (t->expr()) mp.default_value = expr(t->expr());
      } else {
        auto* d = static_cast<G::DefaultParamContext*>(p);
        mp.name = d->ID()->getText();
        mp.name_range = range(d->ID());
        mp.default_value = expr(d->expr());
      }
      m->params.push_back(std::move(mp));
    }
    for (auto* it : c->item()) m->body.push_back(item(it));
    return m;
  }

  ast::EmbryoStmt embryo_stmt(G::EmbryoStmtContext* c) {
    ast::EmbryoStmt s;
    s.range = range(c);
    if (auto* x = dynamic_cast<G::ShapeStmtContext*>(c)) {
      s.kind = ast::EmbryoStmtKind::Assign;
      s.key = x->ID()->getText();
      s.key_range = range(x->ID());
      s.value = expr(x->expr());
    } else if (auto* x = dynamic_cast<G::EmbryoTissueStmtContext*>(c)) {
      s.kind = ast::EmbryoStmtKind::Tissue;
      s.target = qual(x->qualName());
      if (x->expr()) s.where = expr(x->expr());
    } else {
      auto* y = static_cast<G::EmbryoSetStmtContext*>(c);
      s.kind = ast::EmbryoStmtKind::Set;
      s.target = qual(y->qualName());
      s.value = expr(y->expr(0));
      if (y->expr().size() > 1) s.where = expr(y->expr(1));
    }
    return s;
  }

  ast::Arg arg(G::ArgContext* c) {
    ast::Arg a;
    if (c->ID()) {
      a.name = c->ID()->getText();
      a.name_range = range(c->ID());
    }
    a.value = expr(c->expr());
    return a;
  }

  ast::QualName qual(G::QualNameContext* c) {
    ast::QualName q;
    q.range = range(c);
    for (auto* id : c->ID()) q.parts.push_back(id->getText());
    return q;
  }

  ast::ExprPtr binary(antlr4::ParserRuleContext* c, ast::BinOp op, G::ExprContext* l, G::ExprContext* r) {
    auto e = std::make_unique<ast::Expr>(ast::ExprKind::Binary, range(c));
    e->binop = op;
    e->kids.push_back(expr(l));
    e->kids.push_back(expr(r));
    return e;
  }

  ast::ExprPtr expr(G::ExprContext* c) {
    using ast::BinOp;
    // The common case first: each failed dynamic_cast costs.
    if (auto* x = dynamic_cast<G::PostfixExprContext*>(c)) return postfix(x->postfix());
    if (auto* x = dynamic_cast<G::OrExprContext*>(c)) return binary(c, BinOp::Or, x->expr(0), x->expr(1));
    if (auto* x = dynamic_cast<G::AndExprContext*>(c)) return binary(c, BinOp::And, x->expr(0), x->expr(1));
    if (auto* x = dynamic_cast<G::NotExprContext*>(c)) return unary(c, ast::UnOp::Not, x->expr());
    if (auto* x = dynamic_cast<G::NegExprContext*>(c)) return unary(c, ast::UnOp::Neg, x->expr());
    if (auto* x = dynamic_cast<G::CompareExprContext*>(c)) {
      std::string op = x->op->getText();
      BinOp b = op == "<" ? BinOp::Lt : op == "<=" ? BinOp::Le : op == ">" ? BinOp::Gt
              : op == ">=" ? BinOp::Ge : op == "==" ? BinOp::Eq : BinOp::Ne;
      return binary(c, b, x->expr(0), x->expr(1));
    }
    if (auto* x = dynamic_cast<G::AddExprContext*>(c))
      return binary(c, x->op->getText() == "+" ? BinOp::Add : BinOp::Sub, x->expr(0), x->expr(1));
    if (auto* x = dynamic_cast<G::MulExprContext*>(c))
      return binary(c, x->op->getText() == "*" ? BinOp::Mul : BinOp::Div, x->expr(0), x->expr(1));
    if (auto* x = dynamic_cast<G::PowExprContext*>(c)) return binary(c, BinOp::Pow, x->expr(0), x->expr(1));
    if (auto* x = dynamic_cast<G::InExprContext*>(c)) {
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::In, range(c));
      for (int i = 0; i < 3; ++i) e->kids.push_back(expr(x->expr(static_cast<size_t>(i))));
      return e;
    }
    return postfix(static_cast<G::PostfixExprContext*>(c)->postfix());
  }

  ast::ExprPtr unary(antlr4::ParserRuleContext* c, ast::UnOp op, G::ExprContext* x) {
    auto e = std::make_unique<ast::Expr>(ast::ExprKind::Unary, range(c));
    e->unop = op;
    e->kids.push_back(expr(x));
    return e;
  }

  // `a.b.c` on a plain name stays one qualified name (sema splits namespaces
  // from vector components); on anything else each `.id` is a component.
  ast::ExprPtr postfix(G::PostfixContext* c) {
    ast::ExprPtr base = primary(c->primary());
    auto ids = c->ID();
    SourceRange whole = range(c);
    for (auto* id : ids) {
      if (base->kind == ast::ExprKind::Name) {
        base->name.parts.push_back(id->getText());
        base->name.range.end = range(id).end;
        base->range.end = range(id).end;
        continue;
      }
      auto m = std::make_unique<ast::Expr>(ast::ExprKind::Member, SourceRange{f_, whole.begin, range(id).end});
      m->text = id->getText();
      m->text_range = range(id);
      m->kids.push_back(std::move(base));
      base = std::move(m);
    }
    return base;
  }

  ast::ExprPtr primary(G::PrimaryContext* c) {
    SourceRange r = range(c);
    if (auto* n = dynamic_cast<G::NameExprContext*>(c)) {
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::Name, r);
      e->name.parts.push_back(n->ID()->getText());
      e->name.range = r;
      return e;
    }
    if (auto* x = dynamic_cast<G::NumberLitContext*>(c)) {
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::Number, r);
      e->number = std::strtod(x->NUMBER()->getText().c_str(), nullptr);
      return e;
    }
    if (auto* x = dynamic_cast<G::BoolLitContext*>(c)) {
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::Bool, r);
      e->boolean = x->TRUE() != nullptr;
      return e;
    }
    if (auto* x = dynamic_cast<G::StringLitContext*>(c)) {
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::String, r);
      e->text = unquote(x->STRING()->getText());
      return e;
    }
    if (auto* x = dynamic_cast<G::IsExprContext*>(c)) {
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::Is, r);
      e->name = qual(x->qualName());
      return e;
    }
    if (auto* x = dynamic_cast<G::CallExprContext*>(c)) {
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::Call, r);
      e->text = x->ID()->getText();
      e->text_range = range(x->ID());
      for (auto* a : x->arg()) e->args.push_back(arg(a));
      return e;
    }
    if (auto* x = dynamic_cast<G::ParenOrVecContext*>(c)) {
      auto es = x->expr();
      if (es.size() == 1) {
        ast::ExprPtr inner = expr(es[0]);
        return inner;  // parentheses leave no node; the range is the inner one
      }
      auto e = std::make_unique<ast::Expr>(ast::ExprKind::Vec, r);
      for (auto* k : es) e->kids.push_back(expr(k));
      return e;
    }
    auto* n = static_cast<G::NameExprContext*>(c);
    auto e = std::make_unique<ast::Expr>(ast::ExprKind::Name, r);
    e->name.parts.push_back(n->ID()->getText());
    e->name.range = r;
    return e;
  }

  static std::string unquote(const std::string& s) {
    std::string out;
    for (size_t i = 1; i + 1 < s.size(); ++i) {
      if (s[i] == '\\' && i + 2 < s.size()) {
        char n = s[++i];
        out += n == 'n' ? '\n' : n == 't' ? '\t' : n;
      } else {
        out += s[i];
      }
    }
    return out;
  }

 private:
  FileId f_;
};

}  // namespace

// Parses each top-level item with SLL prediction and no error recovery;
// null when any item does not parse cleanly (the caller then parses the
// whole file the slow way, which reports the errors).
std::unique_ptr<ast::File> parse_by_items(FileId id, const std::vector<std::unique_ptr<antlr4::Token>>& all) {
  auto file = std::make_unique<ast::File>();
  file->id = id;
  Builder builder(id);
  size_t begin = 0;
  int depth = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    const antlr4::Token* t = all[i].get();
    if (t->getStopIndex() == t->getStartIndex()) {  // one character: maybe a bracket or ';'
      std::string text = t->getText();
      char ch = text.empty() ? '\0' : text[0];
      if (ch == '(' || ch == '[' || ch == '{') ++depth;
      if (ch == ')' || ch == ']' || ch == '}') --depth;
      if (depth < 0) return nullptr;
      bool ends = depth == 0 && (ch == ';' || ch == '}');
      // `module m(...) { ... }` and blocks end at '}'; a '}' closing a
      // protein block inside a module body is at depth > 0, so not an end.
      if (!ends) continue;
    } else {
      continue;
    }
    std::vector<std::unique_ptr<antlr4::Token>> chunk;
    for (size_t k = begin; k <= i; ++k) chunk.push_back(std::make_unique<antlr4::CommonToken>(all[k].get()));
    chunk.push_back(eof_token(chunk));
    antlr4::ListTokenSource source(std::move(chunk));
    antlr4::CommonTokenStream tokens(&source);
    GenomeParser parser(&tokens);
    parser.removeErrorListeners();
    parser.getInterpreter<antlr4::atn::ParserATNSimulator>()->setPredictionMode(antlr4::atn::PredictionMode::SLL);
    parser.setErrorHandler(std::make_shared<antlr4::BailErrorStrategy>());
    try {
      G::ItemContext* item = parser.item();
      if (tokens.LA(1) != antlr4::Token::EOF) return nullptr;
      file->items.push_back(builder.item(item));
    } catch (const antlr4::ParseCancellationException&) {
      return nullptr;
    }
    begin = i + 1;
  }
  if (begin != all.size() || depth != 0) return nullptr;
  return file;
}

std::unique_ptr<ast::File> parse_file(FileId id, const SourceManager& sm, Diagnostics& diags,
                                      const ParseLimits& limits) {
  const SourceFile& src = sm.file(id);
  size_t errors_before = diags.error_count();
  try {
    antlr4::ANTLRInputStream input(src.text);
    GenomeLexer lexer(&input);
    lexer.removeErrorListeners();  // BAD_CHAR makes every input lexable
    // Not getAllTokens(): it drops the EOF token, and ListTokenSource would
    // then make one at the last token's start (or throw on an empty list).
    std::vector<std::unique_ptr<antlr4::Token>> all;
    for (;;) {
      std::unique_ptr<antlr4::Token> t = lexer.nextToken();
      if (t->getType() == antlr4::Token::EOF) break;
      all.push_back(std::move(t));
    }
    TokenCheck checked = check_tokens(id, all, diags, limits);
    if (!checked.ok) {
      // Drop bad tokens and keep parsing for syntax errors, unless a limit was hit.
      if (checked.limit_hit || diags.saturated()) return nullptr;
      std::vector<std::unique_ptr<antlr4::Token>> good;
      for (size_t i = 0; i < all.size(); ++i) {
        if (checked.drop[i]) continue;
        auto& t = all[i];
        if (t->getType() == GenomeLexer::UNTERMINATED_STRING) {
          // Already reported; the parser sees a string, so nothing cascades from it.
          if (auto* ct = dynamic_cast<antlr4::CommonToken*>(t.get())) ct->setType(GenomeLexer::STRING);
          else continue;
        }
        good.push_back(std::move(t));
      }
      all = std::move(good);
    }
    // Fast path: parse the file one top-level item at a time (split where the
    // bracket depth returns to 0 after a ';' or '}'), so each item's parse
    // tree is freed before the next is built: a large genome then needs little
    // memory and few page faults. Any problem, and the whole file is parsed
    // again below, with error recovery and full diagnostics.
    if (auto fast = parse_by_items(id, all)) return fast;
    all.push_back(eof_token(all));
    antlr4::ListTokenSource source(std::move(all));
    antlr4::CommonTokenStream tokens(&source);
    GenomeParser parser(&tokens);
    ErrorListener listener(id, diags, checked.quiet_lines);
    parser.removeErrorListeners();
    parser.addErrorListener(&listener);
    // Two-stage parsing: fast SLL first, full LL only when SLL reports an error.
    parser.getInterpreter<antlr4::atn::ParserATNSimulator>()->setPredictionMode(antlr4::atn::PredictionMode::SLL);
    parser.setErrorHandler(std::make_shared<antlr4::BailErrorStrategy>());
    G::FileContext* tree = nullptr;
    try {
      tree = parser.file();
    } catch (const antlr4::ParseCancellationException&) {
      tokens.seek(0);
      parser.reset();
      parser.setErrorHandler(std::make_shared<antlr4::DefaultErrorStrategy>());
      parser.getInterpreter<antlr4::atn::ParserATNSimulator>()->setPredictionMode(antlr4::atn::PredictionMode::LL);
      tree = parser.file();
    }
    if (diags.error_count() > errors_before || parser.getNumberOfSyntaxErrors() > 0) return nullptr;
    return Builder(id).file(tree);
  } catch (const StopParsing&) {
    return nullptr;
  } catch (const std::exception& e) {
    // ANTLR's runtime signals some malformed input with exceptions (e.g. in UTF
    // conversion); it is still the user's input, so it is a user error.
    diags.error(SourceRange{id, {1, 1}, {1, 2}}, std::string("cannot parse this file: ") + e.what());
    return nullptr;
  }
}

}  // namespace sds
