// The kernel IR: what one cell computes in one step, as a straight-line list
// of typed scalar instructions (vectors are already split into components)
// followed by the stores into the kernel's outputs. Both the reference
// interpreter and LLVM code generation run exactly this.
#pragma once
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace sds::ir {

enum class Type : uint8_t { F64, Bool };

enum class Op : uint8_t {
  // Leaves.
  Const,       // imm
  Param,       // index: params[index]
  Time, Dt,
  CellX, CellY, CellZ, Radius, Mass, Volume, Age, Generation, Neighbours, OnBoundary,
  Protein,     // index: the cell's concentration
  State,       // index
  GenePrev,    // index: last step's activity
  IsTissue,    // index: tissue == index (bool)
  Random,      // index: call site; uniform [0, 1) from (seed, cell id, step, site)
  // Neighbour reductions. index: the protein. Optional operand a, a guard
  // (bool): where it is false the result is 0 and the loop is not run; lowering
  // guards them with the condition under which an action's value matters.
  NbrMean, NbrMax, NbrMin,  // over neighbours (the cell's own value if none)
  GradX, GradY, GradZ,      // sum_j ((P_j - P_i) / |x_j - x_i|) * (x_j - x_i)
  // Arithmetic on f64.
  Neg, Add, Sub, Mul, Div, Pow, Min, Max, Abs, Exp, Log, Sqrt, Sin, Cos, Floor,
  // Comparisons: f64, f64 -> bool (ordered: false on NaN, except Ne).
  Lt, Le, Gt, Ge, Eq, Ne,
  // Logic and selection.
  And, Or, Not,  // bool
  Select,        // a ? b : c (a: bool; b, c: same type)
  BoolToF64,     // 1.0 or 0.0
};
const char* to_string(Op op);
int arity(Op op);

using Value = int32_t;  // index of the instruction that produces it
constexpr Value kNone = -1;

struct Inst {
  Op op = Op::Const;
  Type type = Type::F64;
  Value a = kNone, b = kNone, c = kNone;
  int32_t index = 0;
  double imm = 0;
};

// Where a store goes (see runtime/abi/sds_kernel.h, SdsOutputs).
enum class Out : uint8_t {
  GeneActivity, ProteinRate, Field, Growth, MoveX, MoveY, MoveZ, Die, Divide,
  DivideX, DivideY, DivideZ, Become, StateValue, StateSet, ProteinValue, ProteinSet
};
const char* to_string(Out o);
// Die, Divide, StateSet and ProteinSet store a bool; Become an f64 tissue
// index (-1: none) converted to int32; all others an f64.
Type store_type(Out o);

struct Store {
  Out out;
  int32_t index = 0;  // gene/protein/field/state for the per-k outputs
  Value value;
};

struct Kernel {
  std::string name;
  int dimensions = 2;
  int32_t genes = 0, proteins = 0, states = 0, fields = 0, params = 0, tissues = 0;
  std::vector<std::string> gene_names, protein_names, state_names, field_names, param_names, tissue_names;
  std::vector<Inst> insts;
  std::vector<Store> stores;
  bool uses_neighbours() const;
  bool reads(Op op) const;  // some instruction is op
};

// Appends instructions with constant folding and hash-consing (an identical
// pure instruction is emitted once).
class Builder {
 public:
  explicit Builder(Kernel& k) : k_(k) {}
  Value emit(Inst i);
  Value constant(double v) { return emit({Op::Const, Type::F64, kNone, kNone, kNone, 0, v}); }
  Value leaf(Op op, int32_t index = 0, Type t = Type::F64) { return emit({op, t, kNone, kNone, kNone, index, 0}); }
  Value unary(Op op, Value a);
  Value binary(Op op, Value a, Value b);
  Value select(Value c, Value a, Value b);
  Value to_f64(Value b) { return unary(Op::BoolToF64, b); }
  void store(Out o, int32_t index, Value v) { k_.stores.push_back({o, index, v}); }
  const Inst& at(Value v) const { return k_.insts[static_cast<size_t>(v)]; }

 private:
  Kernel& k_;
  struct Key {
    Op op; Type type; Value a, b, c; int32_t index; uint64_t imm;
    bool operator==(const Key& o) const {
      return op == o.op && type == o.type && a == o.a && b == o.b && c == o.c && index == o.index && imm == o.imm;
    }
  };
  struct KeyHash { size_t operator()(const Key& k) const; };
  std::unordered_map<Key, Value, KeyHash> memo_;
};

// The scalar semantics of one operation; the interpreter and constant folding
// both use it, so they cannot disagree.
double apply(Op op, double a, double b, double c);

// Text form for `sdsc emit --ir` and golden tests.
std::string print(const Kernel& k);

}  // namespace sds::ir
