#include "embryo.h"

#include <algorithm>
#include <cmath>

#include "abi/sds_kernel.h"
#include "mesh/fill.h"
#include "mesh/outline.h"
#include "support/diagnostics.h"
#include "topology3d/embryo3d.h"     // --- 3D ---
#include "topology3d/topology3d.h"  // --- 3D ---

namespace sds {
namespace {

// What an embryo expression may read about one cell.
struct CellContext {
  const model::Model& m;
  const std::vector<double>& params;
  double pos[3] = {0, 0, 0};
  double radius = 0, volume = 0, mass = 0, neighbours = 0, time = 0;
  bool boundary = false;
  uint64_t id = 0, seed = 0;
};

struct Val {
  double v[3] = {0, 0, 0};
};

Val scalar(double x) {
  Val r;
  r.v[0] = x;
  return r;
}

Val eval(const model::Expr& e, const CellContext& c);

double num(const model::Expr& e, const CellContext& c) { return eval(e, c).v[0]; }

Val eval(const model::Expr& e, const CellContext& c) {
  using model::Op;
  auto k = [&](size_t i) { return num(e.kids[i], c); };
  switch (e.op) {
    case Op::Const: return scalar(e.value);
    case Op::Param: return scalar(c.params.at(static_cast<size_t>(e.index)));
    case Op::Field: return scalar(eval_field(c.m, static_cast<size_t>(e.index), c.pos, c.time, c.params));
    case Op::Cell:
      switch (e.cell) {
        case model::CellVar::X: return scalar(c.pos[0]);
        case model::CellVar::Y: return scalar(c.pos[1]);
        case model::CellVar::Z: return scalar(c.pos[2]);
        case model::CellVar::Position: { Val r; for (int i = 0; i < 3; ++i) r.v[i] = c.pos[i]; return r; }
        case model::CellVar::Radius: return scalar(c.radius);
        case model::CellVar::Volume: return scalar(c.volume);
        case model::CellVar::Mass: return scalar(c.mass);
        case model::CellVar::Neighbours: return scalar(c.neighbours);
        case model::CellVar::OnBoundary: return scalar(c.boundary ? 1 : 0);
        case model::CellVar::Time: return scalar(c.time);
        case model::CellVar::Dt: return scalar(c.m.world.dt);
        default: return scalar(0);  // age, generation: 0 in the embryo
      }
    case Op::Vec: {
      Val r;
      for (size_t i = 0; i < e.kids.size() && i < 3; ++i) r.v[i] = k(i);
      return r;
    }
    case Op::Component: return scalar(eval(e.kids[0], c).v[e.component]);
    case Op::Neg: { Val r = eval(e.kids[0], c); for (double& x : r.v) x = -x; return r; }
    case Op::Add: case Op::Sub: {
      Val a = eval(e.kids[0], c), b = eval(e.kids[1], c);
      for (int i = 0; i < 3; ++i) a.v[i] = e.op == Op::Add ? a.v[i] + b.v[i] : a.v[i] - b.v[i];
      return a;
    }
    case Op::Mul: case Op::Div: {
      bool vl = e.kids[0].type == model::Type::Vec, vr = e.kids[1].type == model::Type::Vec;
      Val a = eval(e.kids[0], c), b = eval(e.kids[1], c);
      if (!vl && !vr) return scalar(e.op == Op::Mul ? a.v[0] * b.v[0] : a.v[0] / b.v[0]);
      Val v = vl ? a : b;
      double s = vl ? b.v[0] : a.v[0];
      for (double& x : v.v) x = e.op == Op::Mul ? x * s : x / s;
      return v;
    }
    case Op::Call:
      switch (e.fn) {
        case model::Builtin::Random: return scalar(sds_random(c.seed, c.id, 0, static_cast<uint64_t>(e.call_site)));
        case model::Builtin::Length: { Val v = eval(e.kids[0], c); return scalar(std::sqrt(v.v[0] * v.v[0] + v.v[1] * v.v[1] + v.v[2] * v.v[2])); }
        case model::Builtin::Dot: { Val a = eval(e.kids[0], c), b = eval(e.kids[1], c); return scalar(a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2]); }
        case model::Builtin::Normalize: {
          Val v = eval(e.kids[0], c);
          double l = std::sqrt(v.v[0] * v.v[0] + v.v[1] * v.v[1] + v.v[2] * v.v[2]);
          for (double& x : v.v) x = l > 0 ? x / l : 0;
          return v;
        }
        default: break;
      }
      [[fallthrough]];
    default: {
      // Every other form is a pure function of its scalar arguments.
      model::Expr folded = e;
      for (auto& kid : folded.kids) {
        double v = num(kid, c);
        kid = model::Expr{};
        kid.op = Op::Const;
        kid.value = v;
      }
      return scalar(model::eval_const(folded, c.params));
    }
    case Op::IsTissue: case Op::Protein: case Op::State: case Op::GeneActivity: case Op::GeneOn:
      SDS_CHECK(false, "embryo: sema let a cell-state read into the embryo");
  }
}

}  // namespace

double eval_field(const model::Model& m, size_t field, const double pos[3], double time,
                  const std::vector<double>& params) {
  CellContext c{m, params};
  for (int i = 0; i < 3; ++i) c.pos[i] = pos[i];
  c.time = time;
  return num(m.fields.at(field).value, c);
}

namespace {
// --- 3D --- TetGen embryos of the 3D shapes (runtime/topology3d/embryo3d.h), about s.cells cells.
std::optional<Complex> embryo_3d(const model::Shape& s, std::string* error) {
  const int cells = static_cast<int>(std::clamp<int64_t>(s.cells, 8, 1 << 30));
  try {
    switch (s.kind) {
      case model::ShapeKind::Sphere: return mesh3d::sphere(s.a, cells);
      case model::ShapeKind::Ellipsoid: return mesh3d::ellipsoid(s.a, s.b, s.c, cells);
      case model::ShapeKind::Box: return mesh3d::box(s.a, s.b, s.c, cells);
      case model::ShapeKind::Mesh: return mesh3d::mesh(s.mesh_path, cells, error);
      default:
        *error = std::string("'") + model::to_string(s.kind) + "' is a 2D shape; a 3D world needs sphere, ellipsoid, box or mesh";
        return std::nullopt;
    }
  } catch (const std::exception& e) {
    *error = std::string(model::to_string(s.kind)) + " embryo: " + e.what();
    return std::nullopt;
  }
}
}  // namespace

bool resolve_shape(model::Shape& s, const std::vector<double>& params, std::string* error) {
  static const char* const kSize[3] = {"first size", "second size", "third size"};
  double* sizes[3] = {&s.a, &s.b, &s.c};
  for (int k = 0; k < 3; ++k) {
    if (s.size_expr[static_cast<size_t>(k)].op == model::Op::Const) continue;  // no param in it
    const double v = model::eval_const(s.size_expr[static_cast<size_t>(k)], params);
    if (!(v > 0) || !std::isfinite(v)) {
      *error = std::string("the ") + model::to_string(s.kind) + "'s " + kSize[k] + " is " + std::to_string(v) +
               " with these params; it must be > 0";
      return false;
    }
    *sizes[k] = v;
  }
  if (s.cells_expr.op != model::Op::Const) {
    const double v = model::eval_const(s.cells_expr, params);
    if (!(v >= 1) || std::floor(v) != v || v > 1e9) {
      *error = std::string("the ") + model::to_string(s.kind) + "'s cells is " + std::to_string(v) +
               " with these params; it must be a whole number in [1, 1000000000]";
      return false;
    }
    s.cells = static_cast<int64_t>(v);
  }
  return true;
}

std::optional<Organism> make_embryo(const model::Model& m, const std::vector<double>& params, std::string* error) {
  return make_embryo(m, m.shape, params, m.world.seed, error);
}

std::optional<Organism> make_embryo(const model::Model& m, const model::Shape& s, const std::vector<double>& params,
                                    std::uint64_t seed, std::string* error) {
  // A count beyond world.max_cells would fail after the mesher's work (hours for 10^9 cells):
  // refuse it first, as the run's max_cells failure (spec §7, exit 3).
  if (s.cells > m.world.max_cells) {
    *error = "the embryo asks for " + std::to_string(s.cells) + " cells, more than world.max_cells = " +
             std::to_string(m.world.max_cells);
    return std::nullopt;
  }
  std::optional<Complex> k3;  // --- 3D ---
  if (m.world.dimensions == 3 && !(k3 = embryo_3d(s, error))) return std::nullopt;
  // Quality embryos (runtime/mesh/fill.h): the shape filled with well-shaped triangles at
  // about `cells` cells, radii at rest length.
  const int64_t cells = std::max<int64_t>(s.cells, 3);
  Complex k(2);
  if (k3) k = std::move(*k3);  // --- 3D ---
  else try {
    switch (s.kind) {
    case model::ShapeKind::Disk: k = mesh::disk(s.a, cells); break;
    case model::ShapeKind::Ellipse: k = mesh::ellipse(s.a, s.b, cells); break;
    case model::ShapeKind::Rect: k = mesh::rect(s.a, s.b, cells); break;
    case model::ShapeKind::Mesh: {
      mesh::Outline outline;
      if (!mesh::read_outline(s.mesh_path, outline, error)) return std::nullopt;
      mesh::centre(outline);
      k = mesh::fill(outline, cells);
      break;
    }
    default:
      *error = std::string("'") + model::to_string(s.kind) + "' is a 3D shape; a 2D world needs disk, ellipse, rect or mesh";
      return std::nullopt;
    }
  } catch (const std::exception& e) {  // the mesher's refusals (sizes, memory): the user's to fix
    *error = std::string(model::to_string(s.kind)) + " embryo: " + e.what();
    return std::nullopt;
  }
  Organism org(std::move(k));
  org.resize(m.proteins.size(), m.states.size(), m.genes.size());
  Complex& cx = org.complex;
  // Per-cell context, then the rules in file order.
  std::vector<double> area(cx.cell_slots(), 0.0);
  for (SimplexIndex t : cx.simplices())
    for (int j = 0; j < cx.simplex_size(); ++j)
      area[cx.simplex(t)[static_cast<size_t>(j)]] += cx.signed_volume(t) / cx.simplex_size();
  for (size_t st = 0; st < m.states.size(); ++st) {
    double v = model::eval_const(m.states[st].init, params);
    for (CellIndex c : cx.cells()) org.state[st][c] = v;
  }
  for (CellIndex c : cx.cells()) org.mass[c] = cell_mass(cx.dim(), cx.radius(c));
  for (const model::EmbryoRule& r : m.embryo) {
    for (CellIndex c : cx.cells()) {
      CellContext ctx{m, params};
      const double* p = cx.position_data(c);
      ctx.pos[0] = p[0];
      ctx.pos[1] = p[1];
      ctx.pos[2] = cx.dim() == 3 ? p[2] : 0.0;  // --- 3D ---
      ctx.radius = cx.radius(c);
      ctx.volume = area[c];
      ctx.mass = org.mass[c];
      ctx.neighbours = static_cast<double>(cx.valence(c));
      ctx.boundary = cx.dim() == 3 ? topo3d::on_boundary(cx, c) : cx.on_boundary(c);  // --- 3D ---
      ctx.id = cx.id(c);
      ctx.seed = seed;
      if (num(r.where, ctx) == 0) continue;
      switch (r.kind) {
        case model::EmbryoRuleKind::Tissue: org.tissue[c] = r.target; break;
        case model::EmbryoRuleKind::SetState: org.state[static_cast<size_t>(r.target)][c] = num(r.value, ctx); break;
        case model::EmbryoRuleKind::SetProtein:
          org.protein[static_cast<size_t>(r.target)][c] = std::min(1.0, std::max(0.0, num(r.value, ctx)));
          break;
      }
    }
  }
  return org;
}

}  // namespace sds
