#include "interp/interp.h"

#include <cmath>
#include <vector>

namespace sds {
namespace {

using ir::Op;

// Neighbour reductions of protein p around cell i (spec §4).
double neighbours(Op op, int32_t p, const SdsCells& c, int64_t i, int dims) {
  const double* P = c.protein[p];
  int32_t b = c.nbr_begin[i], e = c.nbr_begin[i + 1];
  if (op == Op::NbrMean || op == Op::NbrMax || op == Op::NbrMin) {
    // Max and min start from -inf/+inf; with no neighbour the cell's own value.
    double acc = op == Op::NbrMean ? 0.0 : op == Op::NbrMax ? -HUGE_VAL : HUGE_VAL;
    for (int32_t k = b; k < e; ++k) {
      double v = P[c.nbr_index[k]];
      if (op == Op::NbrMean) acc = acc + v;
      else if (op == Op::NbrMax) acc = acc < v ? v : acc;
      else acc = v < acc ? v : acc;
    }
    if (b == e) return P[i];
    return op == Op::NbrMean ? acc / static_cast<double>(e - b) : acc;
  }
  // grad: sum over neighbours of (P_j - P_i) * (x_j - x_i) / |x_j - x_i|,
  // computed as ((P_j - P_i) / |x_j - x_i|) * (x_j - x_i): one division per
  // neighbour. The JIT computes exactly this, in this order.
  double g = 0;
  for (int32_t k = b; k < e; ++k) {
    int32_t j = c.nbr_index[k];
    double dx = c.x[j] - c.x[i], dy = c.y[j] - c.y[i], dz = dims == 3 ? c.z[j] - c.z[i] : 0.0;
    double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(len > 0)) continue;
    double d = op == Op::GradX ? dx : op == Op::GradY ? dy : dz;
    g += ((P[j] - P[i]) / len) * d;
  }
  return g;
}

double leaf(const ir::Inst& in, const SdsCells& c, const SdsGlobals& g, int64_t i, int dims) {
  switch (in.op) {
    case Op::Const: return in.imm;
    case Op::Param: return g.params[in.index];
    case Op::Time: return g.time;
    case Op::Dt: return g.dt;
    case Op::CellX: return c.x[i];
    case Op::CellY: return c.y[i];
    case Op::CellZ: return c.z[i];
    case Op::Radius: return c.radius[i];
    case Op::Mass: return c.mass[i];
    case Op::Volume: return c.volume[i];
    case Op::Age: return c.age[i];
    case Op::Generation: return c.generation[i];
    case Op::Neighbours: return c.nbr_begin[i + 1] - c.nbr_begin[i];
    case Op::OnBoundary: return c.on_boundary[i] ? 1 : 0;
    case Op::Protein: return c.protein[in.index][i];
    case Op::State: return c.state[in.index][i];
    case Op::GenePrev: return c.gene_prev[in.index][i];
    case Op::IsTissue: return c.tissue[i] == in.index ? 1 : 0;
    case Op::Random: return sds_random(g.seed, c.id[i], g.step, static_cast<uint64_t>(in.index));
    default: return neighbours(in.op, in.index, c, i, dims);
  }
}

void store(const ir::Store& s, double v, const SdsOutputs& o, int64_t i) {
  uint8_t flag = v != 0 ? 1 : 0;
  switch (s.out) {
    case ir::Out::GeneActivity: o.gene_activity[s.index][i] = v; break;
    case ir::Out::ProteinRate: o.protein_rate[s.index][i] = v; break;
    case ir::Out::Field: o.field[s.index][i] = v; break;
    case ir::Out::Growth: o.growth[i] = v; break;
    case ir::Out::MoveX: o.move_x[i] = v; break;
    case ir::Out::MoveY: o.move_y[i] = v; break;
    case ir::Out::MoveZ: o.move_z[i] = v; break;
    case ir::Out::Die: o.die[i] = flag; break;
    case ir::Out::Divide: o.divide[i] = flag; break;
    case ir::Out::DivideX: o.divide_x[i] = v; break;
    case ir::Out::DivideY: o.divide_y[i] = v; break;
    case ir::Out::DivideZ: o.divide_z[i] = v; break;
    case ir::Out::Become: o.become[i] = static_cast<int32_t>(v); break;
    case ir::Out::StateValue: o.state_value[s.index][i] = v; break;
    case ir::Out::StateSet: o.state_set[s.index][i] = flag; break;
    case ir::Out::ProteinValue: o.protein_value[s.index][i] = v; break;
    case ir::Out::ProteinSet: o.protein_set[s.index][i] = flag; break;
  }
}

}  // namespace

void interpret(const ir::Kernel& k, const SdsCells& cells, const SdsGlobals& globals, const SdsOutputs& out,
               int64_t begin, int64_t end) {
  std::vector<double> v(k.insts.size());
  for (int64_t i = begin; i < end; ++i) {
    for (size_t n = 0; n < k.insts.size(); ++n) {
      const ir::Inst& in = k.insts[n];
      int ar = ir::arity(in.op);
      if (in.op >= Op::NbrMean && in.op <= Op::GradZ && in.a != ir::kNone && v[static_cast<size_t>(in.a)] == 0) {
        v[n] = 0;  // guarded neighbour loop whose guard is false
        continue;
      }
      if (ar == 0) {
        v[n] = leaf(in, cells, globals, i, k.dimensions);
        continue;
      }
      double a = v[static_cast<size_t>(in.a)];
      double b = ar > 1 ? v[static_cast<size_t>(in.b)] : 0;
      double c = ar > 2 ? v[static_cast<size_t>(in.c)] : 0;
      v[n] = ir::apply(in.op, a, b, c);
    }
    for (const ir::Store& s : k.stores) store(s, v[static_cast<size_t>(s.value)], out, i);
  }
}

}  // namespace sds
