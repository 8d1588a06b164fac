// The genome AST: what the parser produced, before any name is resolved.
// Every node carries its source range; ANTLR types never appear here.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "support/source.h"

namespace sds::ast {

struct QualName {
  std::vector<std::string> parts;
  SourceRange range;
  std::string str() const;
};

enum class ExprKind { Number, Bool, String, Name, Member, Call, Vec, Unary, Binary, In, Is };
enum class UnOp { Neg, Not };
enum class BinOp { Or, And, Lt, Le, Gt, Ge, Eq, Ne, Add, Sub, Mul, Div, Pow };
const char* to_string(BinOp op);
const char* to_string(UnOp op);

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

struct Arg {
  std::string name;  // empty for a positional argument
  SourceRange name_range;
  ExprPtr value;
};

struct Expr {
  ExprKind kind;
  SourceRange range;
  double number = 0;         // Number
  bool boolean = false;      // Bool
  std::string text;          // String (unquoted), Member (component), Call (callee)
  SourceRange text_range;    // Call: the callee name; Member: the component
  QualName name;             // Name (a.b.c), Is (the tissue)
  UnOp unop = UnOp::Neg;
  BinOp binop = BinOp::Add;
  std::vector<ExprPtr> kids; // Member: [base]; Vec: components; Unary: [x];
                             // Binary: [l, r]; In: [x, lo, hi]
  std::vector<Arg> args;     // Call

  Expr(ExprKind k, SourceRange r) : kind(k), range(r) {}
};

enum class ItemKind { Import, Param, Protein, Tissue, State, Field, Gene, Module, Use, World, Embryo };
const char* to_string(ItemKind k);

struct Item {
  ItemKind kind;
  SourceRange range;
  std::string name;        // the declared name, where the item declares one
  SourceRange name_range;
  explicit Item(ItemKind k) : kind(k) {}
  virtual ~Item() = default;
};
using ItemPtr = std::unique_ptr<Item>;

struct Setting {  // key = value; in protein and world blocks
  std::string key;
  SourceRange key_range, range;
  ExprPtr value;
};

struct Import : Item {
  bool is_path = false;
  QualName module;   // import std.segments
  std::string path;  // import "lib/x.genome"
  SourceRange path_range;
  std::string alias; // explicit `as`; else empty
  SourceRange alias_range;
  Import() : Item(ItemKind::Import) {}
};

struct Param : Item {
  ExprPtr value, lo, hi;  // lo/hi null without a range
  Param() : Item(ItemKind::Param) {}
};

struct Protein : Item {
  std::vector<Setting> settings;
  Protein() : Item(ItemKind::Protein) {}
};

struct TissueDecl : Item {
  struct Name { std::string name; SourceRange range; };
  std::vector<Name> names;
  TissueDecl() : Item(ItemKind::Tissue) {}
};

struct State : Item {
  ExprPtr value;
  State() : Item(ItemKind::State) {}
};

struct Field : Item {
  ExprPtr value;
  Field() : Item(ItemKind::Field) {}
};

enum class ActionKind { Produce, Consume, Grow, Divide, Die, Move, Become, Set };
enum class DirKind { None, Along, Toward, AwayFrom };
const char* to_string(ActionKind k);
const char* to_string(DirKind k);

struct Action {
  ActionKind kind;
  SourceRange range;
  QualName target;    // produce/consume: protein; become: tissue; set: state or protein
  ExprPtr value;      // produce/consume rate, grow rate, set value
  DirKind dir = DirKind::None;
  ExprPtr direction;  // divide/move
  ExprPtr speed;      // move (null: speed 1)
};

enum class GeneStmtKind { When, Activity, Action };
struct GeneStmt {
  GeneStmtKind kind;
  SourceRange range;
  ExprPtr expr;   // when/activity
  Action action;  // action
};

struct Gene : Item {
  std::vector<GeneStmt> stmts;
  Gene() : Item(ItemKind::Gene) {}
};

struct ModuleParam {
  std::string name;
  SourceRange name_range;
  std::string type;  // "protein", "tissue", "number", "bool", ...; empty: typed by the default
  SourceRange type_range;
  ExprPtr default_value;
};

struct Module : Item {
  std::vector<ModuleParam> params;
  std::vector<ItemPtr> body;
  Module() : Item(ItemKind::Module) {}
};

struct Use : Item {  // name = the instance name (after `as`)
  QualName module;
  std::vector<Arg> args;
  Use() : Item(ItemKind::Use) {}
};

struct World : Item {
  std::vector<Setting> settings;
  World() : Item(ItemKind::World) {}
};

enum class EmbryoStmtKind { Assign, Tissue, Set };
struct EmbryoStmt {
  EmbryoStmtKind kind;
  SourceRange range;
  std::string key;  // Assign: the key (`shape`)
  SourceRange key_range;
  QualName target;  // Tissue/Set
  ExprPtr value;    // Assign/Set
  ExprPtr where;    // null: everywhere
};

struct Embryo : Item {
  std::vector<EmbryoStmt> stmts;
  Embryo() : Item(ItemKind::Embryo) {}
};

struct File {
  FileId id = kNoFile;
  std::vector<ItemPtr> items;
};

// A stable, indented text form used by `sdsc emit --ast` and golden tests.
std::string print(const File& f, const SourceManager& sm);
std::string print(const Expr& e);  // one-line form, for messages and tests
// A number as the text form and messages show it: shortest round-trip form,
// plain decimals for everyday magnitudes (10, 0.001), exponents otherwise.
std::string format_number(double v);

template <class T> const T& as(const Item& i) { return static_cast<const T&>(i); }

}  // namespace sds::ast
