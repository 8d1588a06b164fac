#include "model/model.h"

#include <algorithm>
#include <array>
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

namespace {
using Vec3 = std::array<double, 3>;

// A constant vector expression ((a, b), v + w, normalize(v), ...) as three
// components; a 2-component vector has z = 0, as a 2D world reads it. Same
// meaning as lowering gives these operations (normalize of zero is zero).
Vec3 eval_vec(const Expr& e, const std::vector<double>& p) {
  auto v = [&](size_t i) { return eval_vec(e.kids[i], p); };
  auto n = [&](size_t i) { return eval_const(e.kids[i], p); };
  switch (e.op) {
    case Op::Vec: return {n(0), n(1), e.kids.size() > 2 ? n(2) : 0.0};
    case Op::Neg: { Vec3 a = v(0); return {-a[0], -a[1], -a[2]}; }
    case Op::Add:
    case Op::Sub: {
      Vec3 a = v(0), b = v(1);
      double s = e.op == Op::Add ? 1 : -1;
      return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
    }
    case Op::Mul: {
      bool vec_left = e.kids[0].type == Type::Vec;
      Vec3 a = v(vec_left ? 0 : 1);
      double f = n(vec_left ? 1 : 0);
      return {a[0] * f, a[1] * f, a[2] * f};
    }
    case Op::Div: { Vec3 a = v(0); double f = n(1); return {a[0] / f, a[1] / f, a[2] / f}; }
    case Op::Call:
      if (e.fn == Builtin::Normalize) {
        Vec3 a = v(0);
        double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        if (!(len > 0)) return {0, 0, 0};
        return {a[0] / len, a[1] / len, a[2] / len};
      }
      break;
    default: break;
  }
  SDS_CHECK(false, std::string("eval_const on a non-constant vector expression: ") + to_string(e.op));
}
}  // namespace

double eval_const(const Expr& e, const std::vector<double>& p) {
  auto k = [&](size_t i) { return eval_const(e.kids[i], p); };
  auto v = [&](size_t i) { return eval_vec(e.kids[i], p); };
  switch (e.op) {
    case Op::Component: return v(0)[static_cast<size_t>(std::clamp(e.component, 0, 2))];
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
        case Builtin::Length: {
          Vec3 a = v(0);
          return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        }
        case Builtin::Dot: {
          Vec3 a = v(0), b = v(1);
          return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        }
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
