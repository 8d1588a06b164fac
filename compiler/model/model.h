// The checked genome: every module instantiated, every name resolved to an
// index, every expression typed. Sema produces it; lowering and the runtime's
// set-up (params, world, embryo) consume it. No AST node survives in here.
#pragma once
#include <cstdint>
#include <array>
#include <string>
#include <vector>

#include "support/source.h"

namespace sds::model {

enum class Type { Number, Bool, Vec, Error };
const char* to_string(Type t);

enum class Builtin {
  Min, Max, Clamp, Pow, Abs, Exp, Log, Sqrt, Sin, Cos, Floor, Sigmoid, Hill, Step, Smoothstep,
  Random, Length, Dot, Normalize, Grad, Mean, MaxNeighbour, MinNeighbour
};
const char* to_string(Builtin b);

enum class CellVar { Radius, Mass, Volume, Age, Generation, Neighbours, OnBoundary, Position, X, Y, Z, Time, Dt };
const char* to_string(CellVar v);

enum class Op {
  Const,        // value (number, or bool as 0/1)
  Param,        // index: params
  Protein,      // index: proteins (the cell's concentration)
  State,        // index: states
  Field,        // index: fields
  GeneActivity, // index: genes; last step's activity (number)
  GeneOn,       // index: genes; last step's activity >= 0.5 (bool)
  Cell,         // cell: CellVar
  IsTissue,     // index: tissues
  Call,         // fn: Builtin; kids: arguments (grad & co: index is the protein)
  Vec,          // kids: 2 or 3 components
  Component,    // component: 0/1/2 of kids[0]
  Neg, Not, Or, And, Lt, Le, Gt, Ge, Eq, Ne, Add, Sub, Mul, Div, Pow,
  In            // kids: x, lo, hi (closed interval)
};
const char* to_string(Op op);

struct Expr {
  Op op = Op::Const;
  Type type = Type::Number;
  SourceRange range;
  double value = 0;    // Const
  int32_t index = -1;  // Param/Protein/State/Field/Gene*/IsTissue; Call: protein for neighbour builtins
  CellVar cell = CellVar::Radius;
  Builtin fn = Builtin::Min;
  int32_t component = 0;
  int32_t call_site = -1;  // random(): unique per call site in the whole model
  std::vector<Expr> kids;
};

struct Param {
  std::string name;
  Type type = Type::Number;
  double value = 0;  // default, already evaluated
  bool has_range = false;
  double lo = 0, hi = 0;
  SourceRange range;
};

struct Protein {
  std::string name;
  Expr diffusion, decay;  // constant expressions over params
  SourceRange range;
};

struct Tissue {
  std::string name;
  SourceRange range;
};

struct State {
  std::string name;
  Expr init;  // constant expression over params
  SourceRange range;
};

struct Field {
  std::string name;
  Expr value;  // of position, time, params and other fields (sema rejects cycles)
  SourceRange range;
};

enum class ActionKind { Produce, Consume, Grow, Divide, Die, Move, Become, Set };
enum class DirKind { None, Along, Toward, AwayFrom };  // toward/away: a point
enum class SetTarget { State, Protein };

struct Action {
  ActionKind kind = ActionKind::Die;
  int32_t target = -1;  // protein (produce/consume/set protein), tissue (become), state (set)
  SetTarget set_target = SetTarget::State;
  Expr value;           // rate (produce/consume/grow) or value (set)
  DirKind dir = DirKind::None;
  Expr direction;       // vec, when dir != None
  Expr speed;           // move: number (1 when not given)
  SourceRange range;
};

enum class Activation { Always, When, Activity };

struct Gene {
  std::string name;
  Activation activation = Activation::Always;
  Expr condition;  // When: bool; Activity: number (clamped to [0, 1])
  std::vector<Action> actions;
  SourceRange range;
};

struct World {
  int dimensions = 2;
  double dt = 0.01;
  int64_t steps = 1000;
  uint64_t seed = 1;
  double spring = 10;
  double volume = 5;
  double damping = 0.5;
  bool collisions = true;
  int64_t max_cells = 1000000;
};

enum class ShapeKind { Disk, Ellipse, Rect, Sphere, Ellipsoid, Box, Mesh };
const char* to_string(ShapeKind k);

struct Shape {
  ShapeKind kind = ShapeKind::Disk;
  // Disk/Sphere: a = radius. Ellipse/Ellipsoid: a, b, c = rx, ry, rz.
  // Rect/Box: a, b, c = width, height, depth.
  double a = 0, b = 0, c = 0;
  int64_t cells = 0;
  std::string mesh_path;  // resolved relative to the genome
  SourceRange range;
  // The checked argument expressions (a, b, c, cells; Const 0 where absent, cells Const of
  // its default): a, b, c and cells above are them folded with the params' defaults, a run
  // evaluates them again with its own params (`sdsc run --set`).
  std::array<Expr, 3> size_expr;
  Expr cells_expr;
};

enum class EmbryoRuleKind { Tissue, SetState, SetProtein };
struct EmbryoRule {  // applied in file order to every cell where `where` holds
  EmbryoRuleKind kind = EmbryoRuleKind::Tissue;
  int32_t target = -1;
  Expr value;  // SetState/SetProtein
  Expr where;  // bool; Const 1 when absent
  SourceRange range;
};

struct Model {
  std::vector<Param> params;
  std::vector<Protein> proteins;
  std::vector<Tissue> tissues;  // tissues[0] is the default
  std::vector<State> states;
  std::vector<Field> fields;
  std::vector<Gene> genes;
  bool runnable = false;  // has world and embryo
  World world;
  Shape shape;
  std::vector<EmbryoRule> embryo;
  int32_t random_sites = 0;
};

// Evaluates a constant expression (Const, Param, arithmetic and pure builtins)
// with the given parameter values. Sema guarantees the expression is constant.
double eval_const(const Expr& e, const std::vector<double>& params);
// Default parameter values, in index order.
std::vector<double> default_params(const Model& m);

}  // namespace sds::model
