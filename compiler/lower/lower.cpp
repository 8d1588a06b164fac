#include "lower/lower.h"

#include <array>

#include "support/diagnostics.h"

namespace sds {
namespace {

using ir::Op;
using ir::Value;
using Vec3 = std::array<Value, 3>;

class Lowering {
 public:
  Lowering(const model::Model& m, ir::Kernel& k) : m_(m), k_(k), b_(k), field_cache_(m.fields.size(), ir::kNone) {}

  void run() {
    // Step 1: gene activities, from last step's state only.
    size_t G = m_.genes.size();
    std::vector<Value> activity(G), fired(G), active(G);
    for (size_t g = 0; g < G; ++g) {
      activity[g] = gene_activity(m_.genes[g]);
      // Discrete actions (die, divide, become, set) fire when the gene is on;
      // rates count where the activity is positive. For `when`, both are the condition.
      if (m_.genes[g].activation == model::Activation::When) {
        fired[g] = active[g] = b_.at(activity[g]).a;
      } else {
        fired[g] = b_.binary(Op::Ge, activity[g], b_.constant(0.5));
        active[g] = b_.binary(Op::Gt, activity[g], b_.constant(0));
      }
      b_.store(ir::Out::GeneActivity, static_cast<int32_t>(g), activity[g]);
    }
    // Steps 2-4: what active genes contribute and request, in file order.
    Value zero = b_.constant(0);
    // Sums start empty (kNone) so a single contribution is not added to 0.
    std::vector<Value> rate(m_.proteins.size(), ir::kNone);
    std::vector<Value> state_val(m_.states.size(), zero), state_set(m_.states.size(), fals());
    std::vector<Value> prot_val(m_.proteins.size(), zero), prot_set(m_.proteins.size(), fals());
    Value growth = ir::kNone, die = fals(), divide = fals(), become = b_.constant(-1);
    Vec3 move{ir::kNone, ir::kNone, ir::kNone}, div_dir{zero, zero, zero};
    for (size_t g = 0; g < G; ++g) {
      Value a = activity[g], on = fired[g], is_active = active[g];
      auto scaled = [&](Value r) { return b_.select(is_active, b_.binary(Op::Mul, a, r), zero); };
      for (const model::Action& act : m_.genes[g].actions) {
        // Rates matter where the gene is active; discrete actions where it fires.
        bool discrete = act.kind == model::ActionKind::Divide || act.kind == model::ActionKind::Become ||
                        act.kind == model::ActionKind::Set || act.kind == model::ActionKind::Die;
        Guard guard(*this, discrete ? on : is_active);
        switch (act.kind) {
          case model::ActionKind::Produce:
          case model::ActionKind::Consume: {
            Value r = scaled(num(act.value));
            Value& acc = rate[static_cast<size_t>(act.target)];
            bool produce = act.kind == model::ActionKind::Produce;
            acc = acc == ir::kNone ? (produce ? r : b_.unary(Op::Neg, r)) : b_.binary(produce ? Op::Add : Op::Sub, acc, r);
            break;
          }
          case model::ActionKind::Grow: growth = sum(growth, scaled(num(act.value))); break;
          case model::ActionKind::Die: die = b_.binary(Op::Or, die, on); break;
          case model::ActionKind::Divide: {
            divide = b_.binary(Op::Or, divide, on);
            Vec3 d = act.dir == model::DirKind::None ? Vec3{zero, zero, zero} : direction(act);
            for (int c = 0; c < 3; ++c) div_dir[c] = b_.select(on, d[c], div_dir[c]);
            break;
          }
          case model::ActionKind::Move: {
            Vec3 d = direction(act);
            Value len = length(d);
            Value speed = num(act.speed);
            Value moving = b_.binary(Op::And, is_active, b_.binary(Op::Gt, len, zero));
            Value k = b_.binary(Op::Div, b_.binary(Op::Mul, a, speed), len);
            for (int c = 0; c < 3; ++c) {
              if (c == 2 && k_.dimensions == 2) break;
              Value f = b_.select(moving, b_.binary(Op::Mul, k, d[c]), zero);
              move[c] = sum(move[c], f);
            }
            break;
          }
          case model::ActionKind::Become: become = b_.select(on, b_.constant(act.target), become); break;
          case model::ActionKind::Set: {
            bool st = act.set_target == model::SetTarget::State;
            size_t t = static_cast<size_t>(act.target);
            Value v = num(act.value);
            Value& val = st ? state_val[t] : prot_val[t];
            Value& set = st ? state_set[t] : prot_set[t];
            val = b_.select(on, v, val);
            set = b_.binary(Op::Or, set, on);
            break;
          }
        }
      }
    }
    auto or_zero = [&](Value v) { return v == ir::kNone ? zero : v; };
    for (size_t p = 0; p < rate.size(); ++p) b_.store(ir::Out::ProteinRate, static_cast<int32_t>(p), or_zero(rate[p]));
    for (size_t f = 0; f < m_.fields.size(); ++f) b_.store(ir::Out::Field, static_cast<int32_t>(f), field(f));
    b_.store(ir::Out::Growth, 0, or_zero(growth));
    b_.store(ir::Out::MoveX, 0, or_zero(move[0]));
    b_.store(ir::Out::MoveY, 0, or_zero(move[1]));
    b_.store(ir::Out::MoveZ, 0, or_zero(move[2]));
    b_.store(ir::Out::Die, 0, die);
    b_.store(ir::Out::Divide, 0, divide);
    b_.store(ir::Out::DivideX, 0, div_dir[0]);
    b_.store(ir::Out::DivideY, 0, div_dir[1]);
    b_.store(ir::Out::DivideZ, 0, div_dir[2]);
    b_.store(ir::Out::Become, 0, become);
    for (size_t s = 0; s < state_val.size(); ++s) {
      b_.store(ir::Out::StateValue, static_cast<int32_t>(s), state_val[s]);
      b_.store(ir::Out::StateSet, static_cast<int32_t>(s), state_set[s]);
    }
    for (size_t p = 0; p < prot_val.size(); ++p) {
      b_.store(ir::Out::ProteinValue, static_cast<int32_t>(p), prot_val[p]);
      b_.store(ir::Out::ProteinSet, static_cast<int32_t>(p), prot_set[p]);
    }
  }

 private:
  const model::Model& m_;
  ir::Kernel& k_;
  ir::Builder b_;
  std::vector<Value> field_cache_;
  // The condition under which the expression being lowered matters (kNone:
  // always). Neighbour loops are only run where it holds.
  Value guard_ = ir::kNone;

  struct Guard {
    Lowering& l;
    Value saved;
    Guard(Lowering& lw, Value g) : l(lw), saved(lw.guard_) { lw.guard_ = g; }
    ~Guard() { l.guard_ = saved; }
  };

  Value neighbour(Op op, int32_t protein) {
    Value g = guard_;
    if (g != ir::kNone && b_.at(g).op == Op::Const) {
      if (b_.at(g).imm == 0) return b_.constant(0);
      g = ir::kNone;
    }
    return b_.emit({op, ir::Type::F64, g, ir::kNone, ir::kNone, protein, 0});
  }

  Value sum(Value acc, Value v) { return acc == ir::kNone ? v : b_.binary(Op::Add, acc, v); }

  Value fals() { return b_.emit({Op::Const, ir::Type::Bool, ir::kNone, ir::kNone, ir::kNone, 0, 0}); }

  Value gene_activity(const model::Gene& g) {
    switch (g.activation) {
      case model::Activation::Always: return b_.constant(1);
      case model::Activation::When: {
        // bool_to_f64 of the condition; run() reads the condition back from it.
        Value c = boolean(g.condition);
        Value a = b_.to_f64(c);
        if (b_.at(a).op != Op::BoolToF64) a = b_.emit({Op::BoolToF64, ir::Type::F64, c, ir::kNone, ir::kNone, 0, 0});
        return a;
      }
      case model::Activation::Activity: {
        Value v = num(g.condition);
        Value zero = b_.constant(0), one = b_.constant(1);
        return clamp(v, zero, one);
      }
    }
    return b_.constant(1);
  }

  Value arith(Op op, const model::Expr& e) {
    Value l = num(e.kids[0]);
    Value r = num(e.kids[1]);
    return b_.binary(op, l, r);
  }

  Value logic(Op op, const model::Expr& e) {
    Value l = boolean(e.kids[0]);
    Value r = boolean(e.kids[1]);
    return b_.binary(op, l, r);
  }

  Value clamp(Value x, Value lo, Value hi) { return b_.binary(Op::Min, b_.binary(Op::Max, x, lo), hi); }

  Vec3 direction(const model::Action& act) {
    Vec3 v = vec(act.direction);
    if (act.dir == model::DirKind::Along) return v;
    Vec3 pos = position();
    Vec3 out;
    for (int c = 0; c < 3; ++c)
      out[c] = act.dir == model::DirKind::Toward ? b_.binary(Op::Sub, v[c], pos[c]) : b_.binary(Op::Sub, pos[c], v[c]);
    if (k_.dimensions == 2) out[2] = b_.constant(0);
    return out;
  }

  Vec3 position() {
    Value z = k_.dimensions == 2 ? b_.constant(0) : b_.leaf(Op::CellZ);
    return {b_.leaf(Op::CellX), b_.leaf(Op::CellY), z};
  }

  Value dot(const Vec3& a, const Vec3& b) {
    // Operands are emitted in separate statements: C++ leaves the order of
    // function arguments unspecified, and the IR must not depend on the compiler.
    Value xx = b_.binary(Op::Mul, a[0], b[0]);
    Value yy = b_.binary(Op::Mul, a[1], b[1]);
    Value s = b_.binary(Op::Add, xx, yy);
    if (k_.dimensions == 3) s = b_.binary(Op::Add, s, b_.binary(Op::Mul, a[2], b[2]));
    return s;
  }

  Value length(const Vec3& a) { return b_.unary(Op::Sqrt, dot(a, a)); }

  Value field(size_t f) {
    if (field_cache_[f] == ir::kNone) field_cache_[f] = num(m_.fields[f].value);
    return field_cache_[f];
  }

  Value boolean(const model::Expr& e) {
    Value v = scalar(e);
    SDS_CHECK(b_.at(v).type == ir::Type::Bool, "lowering: expected a bool");
    return v;
  }

  Value num(const model::Expr& e) {
    Value v = scalar(e);
    SDS_CHECK(b_.at(v).type == ir::Type::F64, "lowering: expected a number");
    return v;
  }

  Value cell(model::CellVar c) {
    using C = model::CellVar;
    switch (c) {
      case C::Radius: return b_.leaf(Op::Radius);
      case C::Mass: return b_.leaf(Op::Mass);
      case C::Volume: return b_.leaf(Op::Volume);
      case C::Age: return b_.leaf(Op::Age);
      case C::Generation: return b_.leaf(Op::Generation);
      case C::Neighbours: return b_.leaf(Op::Neighbours);
      case C::OnBoundary: return b_.leaf(Op::OnBoundary, 0, ir::Type::Bool);
      case C::X: return b_.leaf(Op::CellX);
      case C::Y: return b_.leaf(Op::CellY);
      case C::Z: return k_.dimensions == 2 ? b_.constant(0) : b_.leaf(Op::CellZ);
      case C::Time: return b_.leaf(Op::Time);
      case C::Dt: return b_.leaf(Op::Dt);
      case C::Position: break;
    }
    SDS_CHECK(false, "lowering: position is a vector");
  }

  Value call(const model::Expr& e) {
    using B = model::Builtin;
    std::vector<Value> args;  // scalar arguments, emitted in order
    if (e.fn != B::Length && e.fn != B::Dot && e.fn != B::Normalize)
      for (const model::Expr& k : e.kids) args.push_back(num(k));
    auto arg = [&](size_t i) { return args.at(i); };
    switch (e.fn) {
      case B::Min: return b_.binary(Op::Min, arg(0), arg(1));
      case B::Max: return b_.binary(Op::Max, arg(0), arg(1));
      case B::Clamp: return clamp(arg(0), arg(1), arg(2));
      case B::Pow: return b_.binary(Op::Pow, arg(0), arg(1));
      case B::Abs: return b_.unary(Op::Abs, arg(0));
      case B::Exp: return b_.unary(Op::Exp, arg(0));
      case B::Log: return b_.unary(Op::Log, arg(0));
      case B::Sqrt: return b_.unary(Op::Sqrt, arg(0));
      case B::Sin: return b_.unary(Op::Sin, arg(0));
      case B::Cos: return b_.unary(Op::Cos, arg(0));
      case B::Floor: return b_.unary(Op::Floor, arg(0));
      case B::Sigmoid: {
        Value one = b_.constant(1);
        Value neg = b_.unary(Op::Neg, arg(0));
        Value ex = b_.unary(Op::Exp, neg);
        return b_.binary(Op::Div, one, b_.binary(Op::Add, one, ex));
      }
      case B::Hill: {
        Value n = arg(2);
        Value xn = b_.binary(Op::Pow, arg(0), n), kn = b_.binary(Op::Pow, arg(1), n);
        return b_.binary(Op::Div, xn, b_.binary(Op::Add, kn, xn));
      }
      case B::Step: return b_.to_f64(b_.binary(Op::Ge, arg(0), arg(1)));
      case B::Smoothstep: {
        Value a = arg(0), bb = arg(1), x = arg(2);
        Value num_ = b_.binary(Op::Sub, x, a);
        Value den = b_.binary(Op::Sub, bb, a);
        Value q = b_.binary(Op::Div, num_, den);
        Value zero = b_.constant(0), one = b_.constant(1), two = b_.constant(2), three = b_.constant(3);
        Value t = clamp(q, zero, one);
        Value tt = b_.binary(Op::Mul, t, t);
        Value two_t = b_.binary(Op::Mul, two, t);
        Value poly = b_.binary(Op::Mul, tt, b_.binary(Op::Sub, three, two_t));
        Value same = b_.binary(Op::Eq, bb, a);
        Value stepped = b_.to_f64(b_.binary(Op::Ge, x, bb));
        return b_.select(same, stepped, poly);
      }
      case B::Random: return b_.leaf(Op::Random, e.call_site);
      case B::Length: return length(vec(e.kids[0]));
      case B::Dot: {
        Vec3 a = vec(e.kids[0]);
        Vec3 b = vec(e.kids[1]);
        return dot(a, b);
      }
      case B::Mean: return neighbour(Op::NbrMean, e.index);
      case B::MaxNeighbour: return neighbour(Op::NbrMax, e.index);
      case B::MinNeighbour: return neighbour(Op::NbrMin, e.index);
      case B::Normalize: case B::Grad: break;
    }
    SDS_CHECK(false, "lowering: a vector builtin in scalar position");
  }

  Value scalar(const model::Expr& e) {
    SDS_CHECK(e.type != model::Type::Vec && e.type != model::Type::Error, "lowering: scalar expected");
    switch (e.op) {
      case model::Op::Const:
        if (e.type == model::Type::Bool)
          return b_.emit({Op::Const, ir::Type::Bool, ir::kNone, ir::kNone, ir::kNone, 0, e.value != 0 ? 1.0 : 0.0});
        return b_.constant(e.value);
      case model::Op::Param: {
        Value p = b_.leaf(Op::Param, e.index);
        return e.type == model::Type::Bool ? b_.binary(Op::Ne, p, b_.constant(0)) : p;
      }
      case model::Op::Protein: return b_.leaf(Op::Protein, e.index);
      case model::Op::State: return b_.leaf(Op::State, e.index);
      case model::Op::Field: return field(static_cast<size_t>(e.index));
      case model::Op::GeneActivity: return b_.leaf(Op::GenePrev, e.index);
      case model::Op::GeneOn: {
        Value prev = b_.leaf(Op::GenePrev, e.index);
        return b_.binary(Op::Ge, prev, b_.constant(0.5));
      }
      case model::Op::Cell: return cell(e.cell);
      case model::Op::IsTissue: return b_.leaf(Op::IsTissue, e.index, ir::Type::Bool);
      case model::Op::Call: return call(e);
      case model::Op::Component: return vec(e.kids[0])[static_cast<size_t>(e.component)];
      case model::Op::Neg: return b_.unary(Op::Neg, num(e.kids[0]));
      case model::Op::Not: return b_.unary(Op::Not, boolean(e.kids[0]));
      case model::Op::Or: return logic(Op::Or, e);
      case model::Op::And: return logic(Op::And, e);
      case model::Op::Lt: return arith(Op::Lt, e);
      case model::Op::Le: return arith(Op::Le, e);
      case model::Op::Gt: return arith(Op::Gt, e);
      case model::Op::Ge: return arith(Op::Ge, e);
      case model::Op::Eq:
      case model::Op::Ne: {
        Op op = e.op == model::Op::Eq ? Op::Eq : Op::Ne;
        Value l = scalar(e.kids[0]), r = scalar(e.kids[1]);
        if (b_.at(l).type == ir::Type::Bool) l = b_.to_f64(l);
        if (b_.at(r).type == ir::Type::Bool) r = b_.to_f64(r);
        return b_.binary(op, l, r);
      }
      case model::Op::Add: return arith(Op::Add, e);
      case model::Op::Sub: return arith(Op::Sub, e);
      case model::Op::Mul: return arith(Op::Mul, e);
      case model::Op::Div: return arith(Op::Div, e);
      case model::Op::Pow: return arith(Op::Pow, e);
      case model::Op::In: {
        Value x = num(e.kids[0]);
        Value lo = num(e.kids[1]);
        Value hi = num(e.kids[2]);
        Value above = b_.binary(Op::Ge, x, lo);
        Value below = b_.binary(Op::Le, x, hi);
        return b_.binary(Op::And, above, below);
      }
      case model::Op::Vec: break;
    }
    SDS_CHECK(false, std::string("lowering: unexpected ") + model::to_string(e.op));
  }

  Vec3 vec(const model::Expr& e) {
    SDS_CHECK(e.type == model::Type::Vec, "lowering: vector expected");
    Value zero = b_.constant(0);
    switch (e.op) {
      case model::Op::Vec: {
        Vec3 v{num(e.kids[0]), num(e.kids[1]), e.kids.size() > 2 ? num(e.kids[2]) : zero};
        if (k_.dimensions == 2) v[2] = zero;
        return v;
      }
      case model::Op::Cell: return position();
      case model::Op::Call:
        if (e.fn == model::Builtin::Grad) {
          Value gx = neighbour(Op::GradX, e.index);
          Value gy = neighbour(Op::GradY, e.index);
          Value gz = k_.dimensions == 2 ? zero : neighbour(Op::GradZ, e.index);
          return {gx, gy, gz};
        }
        if (e.fn == model::Builtin::Normalize) {
          Vec3 v = vec(e.kids[0]);
          Value len = length(v);
          Value nonzero = b_.binary(Op::Gt, len, zero);
          Vec3 out;
          for (int c = 0; c < 3; ++c) out[c] = b_.select(nonzero, b_.binary(Op::Div, v[c], len), zero);
          if (k_.dimensions == 2) out[2] = zero;
          return out;
        }
        break;
      case model::Op::Neg: {
        Vec3 v = vec(e.kids[0]);
        return {b_.unary(Op::Neg, v[0]), b_.unary(Op::Neg, v[1]), k_.dimensions == 2 ? zero : b_.unary(Op::Neg, v[2])};
      }
      case model::Op::Add:
      case model::Op::Sub: {
        Vec3 l = vec(e.kids[0]), r = vec(e.kids[1]);
        Op op = e.op == model::Op::Add ? Op::Add : Op::Sub;
        Vec3 out{b_.binary(op, l[0], r[0]), b_.binary(op, l[1], r[1]), b_.binary(op, l[2], r[2])};
        if (k_.dimensions == 2) out[2] = zero;
        return out;
      }
      case model::Op::Mul:
      case model::Op::Div: {
        bool vec_left = e.kids[0].type == model::Type::Vec;
        Vec3 v = vec(e.kids[vec_left ? 0 : 1]);
        Value s = num(e.kids[vec_left ? 1 : 0]);
        Op op = e.op == model::Op::Mul ? Op::Mul : Op::Div;
        Vec3 out;
        for (int c = 0; c < 3; ++c) out[c] = vec_left ? b_.binary(op, v[c], s) : b_.binary(op, s, v[c]);
        if (k_.dimensions == 2) out[2] = zero;
        return out;
      }
      default: break;
    }
    SDS_CHECK(false, std::string("lowering: unexpected vector ") + model::to_string(e.op));
  }
};

}  // namespace

ir::Kernel lower(const model::Model& m, const std::string& name) {
  ir::Kernel k;
  k.name = name;
  k.dimensions = m.runnable ? m.world.dimensions : m.world.dimensions;
  k.genes = static_cast<int32_t>(m.genes.size());
  k.proteins = static_cast<int32_t>(m.proteins.size());
  k.states = static_cast<int32_t>(m.states.size());
  k.fields = static_cast<int32_t>(m.fields.size());
  k.params = static_cast<int32_t>(m.params.size());
  k.tissues = static_cast<int32_t>(m.tissues.size());
  for (const auto& g : m.genes) k.gene_names.push_back(g.name);
  for (const auto& p : m.proteins) k.protein_names.push_back(p.name);
  for (const auto& s : m.states) k.state_names.push_back(s.name);
  for (const auto& f : m.fields) k.field_names.push_back(f.name);
  for (const auto& p : m.params) k.param_names.push_back(p.name);
  for (const auto& t : m.tissues) k.tissue_names.push_back(t.name);
  Lowering(m, k).run();
  return k;
}

}  // namespace sds
