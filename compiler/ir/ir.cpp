#include "ir/ir.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace sds::ir {

const char* to_string(Op op) {
  static const char* n[] = {
      "const", "param", "time", "dt", "cell.x", "cell.y", "cell.z", "radius", "mass", "volume", "age",
      "generation", "neighbours", "on_boundary", "protein", "state", "gene_prev", "is_tissue", "random",
      "nbr_mean", "nbr_max", "nbr_min", "grad.x", "grad.y", "grad.z", "neg", "add", "sub", "mul", "div",
      "pow", "min", "max", "abs", "exp", "log", "sqrt", "sin", "cos", "floor", "lt", "le", "gt", "ge",
      "eq", "ne", "and", "or", "not", "select", "bool_to_f64"};
  return n[static_cast<int>(op)];
}

int arity(Op op) {
  switch (op) {
    case Op::Neg: case Op::Abs: case Op::Exp: case Op::Log: case Op::Sqrt: case Op::Sin: case Op::Cos:
    case Op::Floor: case Op::Not: case Op::BoolToF64:
      return 1;
    case Op::Add: case Op::Sub: case Op::Mul: case Op::Div: case Op::Pow: case Op::Min: case Op::Max:
    case Op::Lt: case Op::Le: case Op::Gt: case Op::Ge: case Op::Eq: case Op::Ne: case Op::And: case Op::Or:
      return 2;
    case Op::Select:
      return 3;
    default:
      return 0;
  }
}

const char* to_string(Out o) {
  static const char* n[] = {"gene_activity", "protein_rate", "field", "growth", "move_x", "move_y",
                            "move_z", "die", "divide", "divide_x", "divide_y", "divide_z", "become",
                            "state_value", "state_set", "protein_value", "protein_set"};
  return n[static_cast<int>(o)];
}

Type store_type(Out o) {
  switch (o) {
    case Out::Die: case Out::Divide: case Out::StateSet: case Out::ProteinSet: return Type::Bool;
    default: return Type::F64;
  }
}

bool Kernel::uses_neighbours() const {
  for (const Inst& i : insts)
    if ((i.op >= Op::NbrMean && i.op <= Op::GradZ) || i.op == Op::Neighbours) return true;
  return false;
}

bool Kernel::reads(Op op) const {
  for (const Inst& i : insts)
    if (i.op == op) return true;
  return false;
}

double apply(Op op, double a, double b, double c) {
  switch (op) {
    case Op::Neg: return -a;
    case Op::Add: return a + b;
    case Op::Sub: return a - b;
    case Op::Mul: return a * b;
    case Op::Div: return a / b;
    case Op::Pow: return std::pow(a, b);
    case Op::Min: return b < a ? b : a;
    case Op::Max: return a < b ? b : a;
    case Op::Abs: return std::fabs(a);
    case Op::Exp: return std::exp(a);
    case Op::Log: return std::log(a);
    case Op::Sqrt: return std::sqrt(a);
    case Op::Sin: return std::sin(a);
    case Op::Cos: return std::cos(a);
    case Op::Floor: return std::floor(a);
    case Op::Lt: return a < b;
    case Op::Le: return a <= b;
    case Op::Gt: return a > b;
    case Op::Ge: return a >= b;
    case Op::Eq: return a == b;
    case Op::Ne: return a != b;
    case Op::And: return (a != 0 && b != 0) ? 1 : 0;
    case Op::Or: return (a != 0 || b != 0) ? 1 : 0;
    case Op::Not: return a != 0 ? 0 : 1;
    case Op::Select: return a != 0 ? b : c;
    case Op::BoolToF64: return a != 0 ? 1 : 0;
    default: return std::nan("");
  }
}

size_t Builder::KeyHash::operator()(const Key& k) const {
  size_t h = static_cast<size_t>(k.op) * 0x9e3779b97f4a7c15ULL;
  for (uint64_t v : {static_cast<uint64_t>(k.a), static_cast<uint64_t>(k.b), static_cast<uint64_t>(k.c),
                     static_cast<uint64_t>(k.index), k.imm, static_cast<uint64_t>(k.type)})
    h = (h ^ v) * 0x100000001b3ULL + (h >> 29);
  return h;
}

Value Builder::emit(Inst i) {
  uint64_t bits;
  std::memcpy(&bits, &i.imm, sizeof bits);
  Key key{i.op, i.type, i.a, i.b, i.c, i.index, bits};
  auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  Value v = static_cast<Value>(k_.insts.size());
  k_.insts.push_back(i);
  memo_.emplace(key, v);
  return v;
}

Value Builder::unary(Op op, Value a) {
  Type t = (op == Op::Not) ? Type::Bool : Type::F64;
  if (at(a).op == Op::Const) return emit({Op::Const, t, kNone, kNone, kNone, 0, apply(op, at(a).imm, 0, 0)});
  return emit({op, t, a, kNone, kNone, 0, 0});
}

Value Builder::binary(Op op, Value a, Value b) {
  Type t = (op >= Op::Lt && op <= Op::Or) ? Type::Bool : Type::F64;
  if (at(a).op == Op::Const && at(b).op == Op::Const)
    return emit({Op::Const, t, kNone, kNone, kNone, 0, apply(op, at(a).imm, at(b).imm, 0)});
  // Identities that are exact in IEEE arithmetic (NaN and -0 included).
  auto is = [&](Value v, double c) { return at(v).op == Op::Const && at(v).type == Type::F64 && at(v).imm == c; };
  if (op == Op::Mul && is(b, 1)) return a;
  if (op == Op::Mul && is(a, 1)) return b;
  if (op == Op::Div && is(b, 1)) return a;
  auto is_bool = [&](Value v, bool c) { return at(v).op == Op::Const && at(v).type == Type::Bool && (at(v).imm != 0) == c; };
  if (op == Op::Or && is_bool(a, false)) return b;
  if (op == Op::Or && is_bool(b, false)) return a;
  if (op == Op::And && is_bool(a, true)) return b;
  if (op == Op::And && is_bool(b, true)) return a;
  return emit({op, t, a, b, kNone, 0, 0});
}

Value Builder::select(Value c, Value a, Value b) {
  if (at(c).op == Op::Const) return at(c).imm != 0 ? a : b;
  if (a == b) return a;
  return emit({Op::Select, at(a).type, c, a, b, 0, 0});
}

namespace {
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  for (int p = 1; p <= 17; ++p) {
    char b2[40];
    std::snprintf(b2, sizeof b2, "%.*g", p, v);
    if (std::strtod(b2, nullptr) == v || std::isnan(v)) return b2;
  }
  return buf;
}

std::string name_of(const std::vector<std::string>& names, int32_t i) {
  return i >= 0 && static_cast<size_t>(i) < names.size() ? names[static_cast<size_t>(i)] : "#" + std::to_string(i);
}
}  // namespace

std::string print(const Kernel& k) {
  std::ostringstream os;
  os << "kernel " << k.name << " dims=" << k.dimensions << " genes=" << k.genes << " proteins=" << k.proteins
     << " states=" << k.states << " fields=" << k.fields << " params=" << k.params << "\n";
  for (size_t v = 0; v < k.insts.size(); ++v) {
    const Inst& i = k.insts[v];
    os << "  %" << v << " = " << to_string(i.op);
    switch (i.op) {
      case Op::Const: os << ' ' << num(i.imm); break;
      case Op::Param: os << ' ' << name_of(k.param_names, i.index); break;
      case Op::Protein: case Op::NbrMean: case Op::NbrMax: case Op::NbrMin:
      case Op::GradX: case Op::GradY: case Op::GradZ:
        os << ' ' << name_of(k.protein_names, i.index);
        break;
      case Op::State: os << ' ' << name_of(k.state_names, i.index); break;
      case Op::GenePrev: os << ' ' << name_of(k.gene_names, i.index); break;
      case Op::IsTissue: os << ' ' << name_of(k.tissue_names, i.index); break;
      case Op::Random: os << " site " << i.index; break;
      default: break;
    }
    int n = 0;
    for (Value x : {i.a, i.b, i.c})
      if (x != kNone) os << (n++ ? ", %" : " %") << x;
    os << " : " << (i.type == Type::Bool ? "bool" : "f64") << "\n";
  }
  for (const Store& s : k.stores) {
    os << "  store " << to_string(s.out);
    switch (s.out) {
      case Out::GeneActivity: os << '[' << name_of(k.gene_names, s.index) << ']'; break;
      case Out::ProteinRate: case Out::ProteinValue: case Out::ProteinSet:
        os << '[' << name_of(k.protein_names, s.index) << ']';
        break;
      case Out::Field: os << '[' << name_of(k.field_names, s.index) << ']'; break;
      case Out::StateValue: case Out::StateSet: os << '[' << name_of(k.state_names, s.index) << ']'; break;
      default: break;
    }
    os << " = %" << s.value << "\n";
  }
  return os.str();
}

}  // namespace sds::ir
