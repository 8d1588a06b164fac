#include "model/model.h"

#include <algorithm>
#include <cmath>

#include "support/diagnostics.h"

namespace sds::model {

const char* to_string(Type t) {
  static const char* n[] = {"number", "bool", "vec", "<error>"};
  return n[static_cast<int>(t)];
}
const char* to_string(Builtin b) {
  static const char* n[] = {"min", "max", "clamp", "pow", "abs", "exp", "log", "sqrt", "sin", "cos",
                            "floor", "sigmoid", "hill", "step", "smoothstep", "random", "length",
                            "dot", "normalize", "grad", "mean", "max_neighbour", "min_neighbour"};
  return n[static_cast<int>(b)];
}
const char* to_string(CellVar v) {
  static const char* n[] = {"radius", "mass", "volume", "age", "generation", "neighbours",
                            "on_boundary", "position", "x", "y", "z", "time", "dt"};
  return n[static_cast<int>(v)];
}
const char* to_string(Op op) {
  static const char* n[] = {"const", "param", "protein", "state", "field", "gene", "gene_on", "cell",
                            "is", "call", "vec", "component", "neg", "not", "or", "and", "lt", "le",
                            "gt", "ge", "eq", "ne", "add", "sub", "mul", "div", "pow", "in"};
  return n[static_cast<int>(op)];
}
const char* to_string(ShapeKind k) {
  static const char* n[] = {"disk", "ellipse", "rect", "sphere", "ellipsoid", "box", "mesh"};
  return n[static_cast<int>(k)];
}

double eval_const(const Expr& e, const std::vector<double>& p) {
  auto k = [&](size_t i) { return eval_const(e.kids[i], p); };
  switch (e.op) {
    case Op::Const: return e.value;
    case Op::Param: return p.at(static_cast<size_t>(e.index));
    case Op::Neg: return -k(0);
    case Op::Not: return k(0) != 0 ? 0 : 1;
    case Op::Or: return (k(0) != 0 || k(1) != 0) ? 1 : 0;
    case Op::And: return (k(0) != 0 && k(1) != 0) ? 1 : 0;
    case Op::Lt: return k(0) < k(1);
    case Op::Le: return k(0) <= k(1);
    case Op::Gt: return k(0) > k(1);
    case Op::Ge: return k(0) >= k(1);
    case Op::Eq: return k(0) == k(1);
    case Op::Ne: return k(0) != k(1);
    case Op::Add: return k(0) + k(1);
    case Op::Sub: return k(0) - k(1);
    case Op::Mul: return k(0) * k(1);
    case Op::Div: return k(0) / k(1);
    case Op::Pow: return std::pow(k(0), k(1));
    case Op::In: { double x = k(0); return x >= k(1) && x <= k(2); }
    case Op::Call:
      switch (e.fn) {
        case Builtin::Min: return std::min(k(0), k(1));
        case Builtin::Max: return std::max(k(0), k(1));
        case Builtin::Clamp: return std::min(std::max(k(0), k(1)), k(2));
        case Builtin::Pow: return std::pow(k(0), k(1));
        case Builtin::Abs: return std::fabs(k(0));
        case Builtin::Exp: return std::exp(k(0));
        case Builtin::Log: return std::log(k(0));
        case Builtin::Sqrt: return std::sqrt(k(0));
        case Builtin::Sin: return std::sin(k(0));
        case Builtin::Cos: return std::cos(k(0));
        case Builtin::Floor: return std::floor(k(0));
        case Builtin::Sigmoid: return 1 / (1 + std::exp(-k(0)));
        case Builtin::Hill: {
          double xn = std::pow(k(0), k(2)), kn = std::pow(k(1), k(2));
          return xn / (kn + xn);
        }
        case Builtin::Step: return k(0) >= k(1) ? 1 : 0;
        case Builtin::Smoothstep: {
          double a = k(0), b = k(1), x = k(2);
          double t = b == a ? (x >= b ? 1 : 0) : std::clamp((x - a) / (b - a), 0.0, 1.0);
          return t * t * (3 - 2 * t);
        }
        default: break;
      }
      break;
    default: break;
  }
  SDS_CHECK(false, std::string("eval_const on a non-constant expression: ") + to_string(e.op));
}

std::vector<double> default_params(const Model& m) {
  std::vector<double> v;
  for (const Param& p : m.params) v.push_back(p.value);
  return v;
}

}  // namespace sds::model
