// Forces, energy and the sub-stepped velocity-Verlet integrator for 2D and 3D complexes.
#include "physics/physics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sds::physics {
namespace {

template <int Dim>
using Vec = std::array<double, Dim>;

template <int Dim>
Vec<Dim> load(const std::array<std::span<double>, Dim>& p, std::int32_t i) {
  Vec<Dim> v;
  for (int d = 0; d < Dim; ++d) v[d] = p[d][i];
  return v;
}

template <int Dim>
Vec<Dim> sub(const Vec<Dim>& a, const Vec<Dim>& b) {
  Vec<Dim> v;
  for (int d = 0; d < Dim; ++d) v[d] = a[d] - b[d];
  return v;
}

template <int Dim>
double norm(const Vec<Dim>& a) {
  double s = 0;
  for (int d = 0; d < Dim; ++d) s += a[d] * a[d];
  return std::sqrt(s);
}

Vec<3> cross(const Vec<3>& a, const Vec<3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Signed measure of a simplex and its gradient with respect to each vertex.
template <int Dim>
struct Measure {
  double value;
  std::array<Vec<Dim>, Dim + 1> gradient;
};

Measure<2> measure(const std::array<Vec<2>, 3>& p) {
  Measure<2> m;
  m.value = 0.5 * ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]));
  for (int k = 0; k < 3; ++k) {  // ∂A/∂p_k = ½ perp(p_{k+1} − p_{k+2}) for a ccw triangle
    const Vec<2>& b = p[(k + 1) % 3];
    const Vec<2>& c = p[(k + 2) % 3];
    m.gradient[k] = {0.5 * (b[1] - c[1]), 0.5 * (c[0] - b[0])};
  }
  return m;
}

Measure<3> measure(const std::array<Vec<3>, 4>& p) {
  Measure<3> m;
  const Vec<3> b = sub<3>(p[1], p[0]), c = sub<3>(p[2], p[0]), d = sub<3>(p[3], p[0]);
  const Vec<3> cd = cross(c, d), db = cross(d, b), bc = cross(b, c);
  m.value = (b[0] * cd[0] + b[1] * cd[1] + b[2] * cd[2]) / 6;
  for (int k = 0; k < 3; ++k) {
    m.gradient[1][k] = cd[k] / 6;
    m.gradient[2][k] = db[k] / 6;
    m.gradient[3][k] = bc[k] / 6;
    m.gradient[0][k] = -(cd[k] + db[k] + bc[k]) / 6;
  }
  return m;
}

template <int Dim>
std::array<Vec<Dim>, Dim + 1> corners(const Bodies<Dim>& bodies, const std::array<std::int32_t, Dim + 1>& s) {
  std::array<Vec<Dim>, Dim + 1> p;
  for (int k = 0; k <= Dim; ++k) p[k] = load<Dim>(bodies.position, s[k]);
  return p;
}

template <int Dim>
double rest_measure(const Bodies<Dim>& bodies, const std::array<std::int32_t, Dim + 1>& s) {
  const auto r = [&](int k) { return bodies.radius[s[k]]; };
  if constexpr (Dim == 2) {
    return rest_area(r(0), r(1), r(2));
  } else {
    return rest_volume({r(0) + r(1), r(0) + r(2), r(0) + r(3), r(1) + r(2), r(1) + r(3), r(2) + r(3)});
  }
}

template <int Dim>
void rest_measures(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, std::vector<double>& rest,
                   ChunkRunner* runner = nullptr) {
  rest.resize(connectivity.simplices.size());
  for_chunks(runner, chunk_count(rest.size()), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, rest.size());
    for (std::size_t s = r.begin; s < r.end; ++s) rest[s] = rest_measure<Dim>(bodies, connectivity.simplices[s]);
  });
}

// Per-element bound on the stiffest mode. H = Σ_e P_eᵀ H_e P_e over the elements (edges and
// simplices), so xᵀHx <= Σ_e λ_max(H_e) |x_e|² = Σ_i |x_i|² R_i with R_i = Σ_{e ∋ i} λ_max(H_e),
// and λ_max(M⁻¹H) <= max_i R_i / m_i (bound_of_rows). Each element's λ_max is bounded in closed
// form, much tighter than Gershgorin's absolute row sums of H:
// - an edge's Hessian is [[K, −K], [−K, K]] with K = 2kd (u uᵀ + (1 − L0/|e|)(I − u uᵀ)), whose
//   eigenvalues are 2kd and 2kd (1 − L0/|e|) <= 2kd: λ_max(H_e) = 2 λ_max(K) = 4kd exactly;
// - a simplex's Hessian is 2kv (g gᵀ + (vol − vol*) ∇²vol): λ_max <= 2kv (|g|² + |vol − vol*| ‖∇²vol‖₂),
//   ‖∇²area‖₂ = √3/2 exactly (a constant matrix), and ∇²volume has off-diagonal 3×3 blocks
//   ±[e_cd]ₓ / 6 (e_cd the edge opposite the pair ab), so by block Gershgorin ‖∇²volume‖₂ <= the
//   largest perimeter of a face / 6.
constexpr double kEdgeCurvature = 4;  // λ_max(H_e) / kd

// A triangle's λ_max bound over kv, 2 (|g|² + |area − area*| √3/2); a tetrahedron's is in tet_rows().
double triangle_curvature(const Measure<2>& m, double excess) {
  double g2 = 0;
  for (int v = 0; v <= 2; ++v)
    for (int k = 0; k < 2; ++k) g2 += m.gradient[v][k] * m.gradient[v][k];
  return 2 * (g2 + std::abs(excess) * (std::sqrt(3.0) / 2));  // times kv
}

// Adds −∇E to force, element by element (the serial reference of the step's passes).
template <int Dim>
void elastic_forces(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, const Params& params,
                    std::span<const double> rest, std::array<std::vector<double>, Dim>& force) {
  for (const auto& e : connectivity.edges) {
    const Vec<Dim> d = sub<Dim>(load<Dim>(bodies.position, e[1]), load<Dim>(bodies.position, e[0]));
    const double length = norm<Dim>(d);
    const double rest_length = bodies.radius[e[0]] + bodies.radius[e[1]];
    if (!(length > 0)) continue;  // coincident cells: no direction to push along
    const double stretch = length - rest_length;
    const double scale = 2 * params.kd * stretch / length;  // |F| = 2 kd stretch, along d
    for (int k = 0; k < Dim; ++k) {
      force[k][e[0]] += scale * d[k];
      force[k][e[1]] -= scale * d[k];
    }
  }
  for (std::size_t s = 0; s < connectivity.simplices.size(); ++s) {
    const auto& simplex = connectivity.simplices[s];
    const auto p = corners<Dim>(bodies, simplex);
    const Measure<Dim> m = measure(p);
    const double scale = -2 * params.kv * (m.value - rest[s]);
    for (int v = 0; v <= Dim; ++v)
      for (int k = 0; k < Dim; ++k) force[k][simplex[v]] += scale * m.gradient[v][k];
  }
}

// λ_max(M⁻¹H) <= max_i R_i / m_i, from the per-element row sums.
template <int Dim>
double bound_of_rows(const Bodies<Dim>& bodies, const std::vector<double>& row) {
  double bound = 0;
  for (std::size_t i = 0; i < row.size(); ++i) bound = std::max(bound, row[i] / bodies.mass[i]);
  return bound;
}

}  // namespace

double rest_area(double ra, double rb, double rc) {
  // Heron with sides rb+rc, ra+rc, ra+rb: s = ra+rb+rc and s − a = ra, etc.
  return std::sqrt((ra + rb + rc) * ra * rb * rc);
}

double rest_volume(const std::array<double, 6>& l) {
  // Cayley–Menger in closed form: with corner 0's edges a, b, c (to 1, 2, 3) and the opposite
  // ones, 2 u_j·u_k = |u_j|² + |u_k|² − |u_j − u_k|² gives the Gram determinant of u_1, u_2, u_3,
  // 36 V² = a²b²c² + XYZ/4 − (a²X² + b²Y² + c²Z²)/4 with X = b² + c² − |e_23|², Y = a² + c² − |e_13|²,
  // Z = a² + b² − |e_12|² (= 2 u_2·u_3, 2 u_1·u_3, 2 u_1·u_2). Negative: no such tetrahedron.
  const double a2 = l[0] * l[0], b2 = l[1] * l[1], c2 = l[2] * l[2];
  const double x = b2 + c2 - l[5] * l[5], y = a2 + c2 - l[4] * l[4], z = a2 + b2 - l[3] * l[3];
  const double v144 = 4 * a2 * b2 * c2 + x * y * z - (a2 * x * x + b2 * y * y + c2 * z * z);  // 144 V²
  return v144 > 0 ? std::sqrt(v144 / 144) : 0.0;
}

template <int Dim>
Energy Physics<Dim>::energy(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, const Params& params) {
  Energy energy;
  for (const auto& e : connectivity.edges) {
    const double length = norm<Dim>(sub<Dim>(load<Dim>(bodies.position, e[1]), load<Dim>(bodies.position, e[0])));
    const double stretch = length - (bodies.radius[e[0]] + bodies.radius[e[1]]);
    energy.edges += params.kd * stretch * stretch;
  }
  for (const auto& s : connectivity.simplices) {
    const double excess = measure(corners<Dim>(bodies, s)).value - rest_measure<Dim>(bodies, s);
    energy.simplices += params.kv * excess * excess;
  }
  for (std::size_t i = 0; i < bodies.mass.size(); ++i) {
    double v2 = 0;
    for (int k = 0; k < Dim; ++k) v2 += bodies.velocity[k][i] * bodies.velocity[k][i];
    energy.kinetic += 0.5 * bodies.mass[i] * v2;
  }
  return energy;
}

template <int Dim>
void Physics<Dim>::add_elastic_forces(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                                      const Params& params, std::array<std::vector<double>, Dim>& force) {
  std::vector<double> rest;
  rest_measures<Dim>(bodies, connectivity, rest);
  elastic_forces<Dim>(bodies, connectivity, params, rest, force);
}

template <int Dim>
double Physics<Dim>::stiffness_bound(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                                     const Params& params, std::vector<double>* rows,
                                     std::vector<double>* blocks) {
  Physics<Dim> physics;  // the bound step() takes at these positions (the passes leave the bodies as they are)
  physics.prepare(bodies, connectivity, false);
  physics.element_pass(connectivity, params, true);
  physics.cell_pass(bodies, connectivity, physics.inc_, params, {true, 0, 1, 0});
  if (rows) *rows = physics.row_;
  if (blocks) *blocks = physics.block_;
  return physics.bound(bodies);
}

// Cell i's incidence: its edges (2·edge + 1 if i is the edge's second cell) and its simplex
// corners ((Dim + 1)·simplex + corner), each in increasing order. Taken from the connectivity
// when it has them, otherwise built here by counting sort.
template <int Dim>
Incidence Physics<Dim>::incidence(const Connectivity<Dim>& connectivity, std::size_t cells) {
  // 3D reads no simplex incidence: its cell pass visits the simplices by chunks of cells.
  constexpr bool simplices = Dim == 2;
  if (!connectivity.cell_edge_start.empty() && (!simplices || !connectivity.cell_simplex_start.empty()))
    return {connectivity.cell_edge_start, connectivity.cell_edges, connectivity.cell_simplex_start,
            connectivity.cell_simplices};
  auto build = [cells](auto&& items, std::size_t count, std::vector<std::int32_t>& start,
                       std::vector<std::int32_t>& list) {
    start.assign(cells + 1, 0);
    for (std::size_t i = 0; i < count; ++i) items(i, [&](std::int32_t cell, std::int32_t) { ++start[cell + 1]; });
    for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    list.resize(static_cast<std::size_t>(start[cells]));
    std::vector<std::int32_t> cursor(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < count; ++i)
      items(i, [&](std::int32_t cell, std::int32_t item) { list[static_cast<std::size_t>(cursor[cell]++)] = item; });
  };
  build(
      [&](std::size_t e, auto&& add) {
        for (int side = 0; side < 2; ++side) add(connectivity.edges[e][side], static_cast<std::int32_t>(2 * e + side));
      },
      connectivity.edges.size(), own_edge_start_, own_edges_);
  if constexpr (simplices)
    build(
        [&](std::size_t s, auto&& add) {
          for (int v = 0; v <= Dim; ++v) add(connectivity.simplices[s][v], static_cast<std::int32_t>((Dim + 1) * s + v));
        },
        connectivity.simplices.size(), own_simplex_start_, own_simplices_);
  return {own_edge_start_, own_edges_, own_simplex_start_, own_simplices_};
}

namespace {

// The area of a triangle from its corners, in exactly measure()'s operations (the same bits).
double measure_value(const double* p0, const double* p1, const double* p2) {
  return 0.5 * ((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]));
}

// 6 ∂volume/∂p_v of a tetrahedron (p0, p1, p2, p3) is one cross product of two edges of the face
// opposite v, (p_a − p_o) × (p_b − p_o) with (o, a, b) = kFace[v] = (1, 3, 2), (0, 2, 3), (0, 3, 1),
// (0, 1, 2): (p2−p0)×(p3−p0), (p3−p0)×(p1−p0), (p1−p0)×(p2−p0) for v = 1, 2, 3 (measure()'s
// gradients before their division by 6, folded into the element's force factor) and
// (p3−p1)×(p2−p1) for v = 0 (equal to minus their sum). The cell pass computes these four.

// A tetrahedron's parts of the stiffness bounds (3D), from its corners p and its excess vol − vol*:
// returns its Hessian bound 2kv (|g|² + |vol − vol*| ‖∇²vol‖₂) (the largest face perimeter / 6
// bounds ‖∇²vol‖₂, see kEdgeCurvature), and writes per corner v its part of the block bound,
// λ_max(2kv g_v g_vᵀ) / m_v = 2kv |g_v|² / m_v for its diagonal block (λ_max of a sum is at most
// the sum of the λ_max) plus Σ_{w≠v} 2kv (|g_v| |g_w| + |vol − vol*| |e_kq| / 6) / sqrt(m_v m_w)
// for its couplings (k, q the other two corners). Each edge length and gradient norm is taken once,
// and no division (these run for every tetrahedron at the start of every step; the bound's
// relative margin covers the roundings of 1/6 and 1/36).
double tet_rows(const double* const p[4], double excess, double kv, const double* ism, double* out) {
  constexpr double kSixth = 1.0 / 6, kThirtySixth = 1.0 / 36;
  Vec<3> q[4];
  for (int v = 0; v < 4; ++v) q[v] = {p[v][0], p[v][1], p[v][2]};
  const Vec<3> e1 = sub<3>(q[1], q[0]), e2 = sub<3>(q[2], q[0]), e3 = sub<3>(q[3], q[0]);
  // 6 ∂vol/∂p_v: (p2−p0)×(p3−p0), (p3−p0)×(p1−p0), (p1−p0)×(p2−p0), and minus their sum for p0.
  Vec<3> g[4] = {{}, cross(e2, e3), cross(e3, e1), cross(e1, e2)};
  for (int k = 0; k < 3; ++k) g[0][k] = -(g[1][k] + g[2][k] + g[3][k]);
  // The squares of the four gradients and the six edges, then their square roots in one loop.
  const auto square = [](const Vec<3>& d) { return d[0] * d[0] + d[1] * d[1] + d[2] * d[2]; };
  const double sq[10] = {square(g[0]), square(g[1]), square(g[2]), square(g[3]),
                         square(e1),   square(e2),   square(e3),   square(sub<3>(q[2], q[1])),
                         square(sub<3>(q[3], q[1])), square(sub<3>(q[3], q[2]))};  // 01 02 03 12 13 23
  double root[10];
  for (int i = 0; i < 10; ++i) root[i] = std::sqrt(sq[i]);
  const double gg = sq[0] + sq[1] + sq[2] + sq[3];
  const double gn[4] = {root[0] * kSixth, root[1] * kSixth, root[2] * kSixth, root[3] * kSixth};  // |∂vol/∂p_v|
  const double l01 = root[4], l02 = root[5], l03 = root[6], l12 = root[7], l13 = root[8], l23 = root[9];
  const double perimeter = std::max(std::max(l12 + l23 + l13, l02 + l23 + l03), std::max(l01 + l13 + l03, l01 + l12 + l02));
  const double ex = std::abs(excess), two_kv = 2 * kv;
  // The couplings c_vw = |g_v| |g_w| + |vol − vol*| |e_kq| / 6, e_kq the edge opposite vw.
  const double x6 = ex * kSixth;
  const double c01 = gn[0] * gn[1] + x6 * l23, c02 = gn[0] * gn[2] + x6 * l13, c03 = gn[0] * gn[3] + x6 * l12;
  const double c12 = gn[1] * gn[2] + x6 * l03, c13 = gn[1] * gn[3] + x6 * l02, c23 = gn[2] * gn[3] + x6 * l01;
  const double off[4] = {c01 * ism[1] + c02 * ism[2] + c03 * ism[3], c01 * ism[0] + c12 * ism[2] + c13 * ism[3],
                         c02 * ism[0] + c12 * ism[1] + c23 * ism[3], c03 * ism[0] + c13 * ism[1] + c23 * ism[2]};
  for (int v = 0; v < 4; ++v) out[v] = two_kv * ism[v] * (gn[v] * gn[v] * ism[v] + off[v]);
  return two_kv * (gg * kThirtySixth + ex * perimeter * kSixth);
}

}  // namespace

// 2D: per triangle, in parallel chunks, at the positions x_ (cells' coordinates interleaved): the
// factor of its force, −2kv (area − area*) (its force on a corner is that times the gradient
// there), with `rows` also its Hessian bound. The cell pass recomputes the directions from the
// same positions: one value per triangle instead of six in memory (the same bits as storing the
// forces per element). The edges need no pass of their own: the cell pass computes an edge's
// factor from its two ends (measured: 1-2% faster in 2D than a factor per edge stored here and
// gathered there, the same in 3D). 3D: nothing; the cell pass computes each tetrahedron's factor
// and bounds where it reads its corners.
template <int Dim>
void Physics<Dim>::element_pass(const Connectivity<Dim>& connectivity, const Params& params, bool rows) {
  if constexpr (Dim == 2) {
    const std::size_t simplices = connectivity.simplices.size();
    simplex_scale_.resize(simplices);
    if (rows) simplex_row_.resize(simplices);
    const double two_kv = 2 * params.kv;
    const double* x = x_.data();
    for_chunks(runner, chunk_count(simplices), [&](std::size_t chunk) {
      const ChunkRange r = chunk_range(chunk, simplices);
      for (std::size_t s = r.begin; s < r.end; ++s) {
        const auto& simplex = connectivity.simplices[s];
        const double* p[3];
        for (int v = 0; v < 3; ++v) p[v] = x + static_cast<std::size_t>(simplex[v]) * 2;
        simplex_scale_[s] = -two_kv * (measure_value(p[0], p[1], p[2]) - rest_[s]);
        if (rows) {
          std::array<Vec<2>, 3> corner;
          for (int v = 0; v < 3; ++v)
            for (int k = 0; k < 2; ++k) corner[v][k] = p[v][k];
          const Measure<2> m = measure(corner);
          simplex_row_[s] = params.kv * triangle_curvature(m, m.value - rest_[s]);
        }
      }
    });
  }
}

// Cell i's row of the block Gershgorin bound on λ_max(M^{-1/2} H M^{-1/2}) (3D): every eigenvalue
// lies within Σ_{j≠i} ‖A_ij‖ of the spectrum of A_ii for some i (Feingold–Varga), A_ij = H_ij /
// sqrt(m_i m_j), so λ_max <= max_i B_i with B_i = λ̄(H_ii) / m_i + Σ_{j≠i} ‖H_ij‖ / sqrt(m_i m_j)
// (λ̄ the largest 3×3 Gershgorin row of H_ii). Blocks of the elements at x_:
// - edge ij: H_ii = −H_ij = K = 2kd (u uᵀ + c (I − u uᵀ)), c = 1 − L0/|e|, ‖K‖ = 2kd max(1, |c|);
// - simplex: H = 2kv (g gᵀ + (vol − vol*) ∇²vol), ∇²vol zero on the diagonal blocks and
//   ±[e_kl]ₓ / 6 on the block ij (e_kl the edge joining the other two corners), so
//   H_ii = 2kv g_i g_iᵀ and ‖H_ij‖ <= 2kv (|g_i| |g_j| + |vol − vol*| |e_kl| / 6).
// Unlike the per-element sums it neither counts an element's whole λ_max at each of its corners
// nor adds the springs' directions as if they were parallel, and a light cell among heavier
// neighbours is charged sqrt(m_i m_j), not m_i, for its couplings. Coincident cells: +∞ (the
// per-element bound then holds).
// From the cell pass's sums over i's springs (dd: Σ 2kd (1 − c)/|e|² d dᵀ as xx yy zz xy xz yz,
// c_term = 2kd Σ c, couplings = Σ 2kd max(1, |c|) / sqrt(m_j)): the springs' part of B_i,
// λ̄(springs' H_ii) / m_i + couplings / sqrt(m_i). The cell pass adds its corners' simplex parts
// and a relative margin for the rounding of these sums (the bound must not fall below λ_max):
// B_i = (1 + 1e-9) (springs + simplices), or +∞ for a cell coincident with a neighbour.
namespace {
double spring_block(const double* dd, double c_term, double couplings, double mass, double inv_sqrt_mass) {
  const double a = std::abs(dd[3]), b = std::abs(dd[4]), c = std::abs(dd[5]);
  // λ̄ of the springs' part of H_ii: its largest Gershgorin row (>= 0: no springs, no row).
  const double row = std::max(std::max(0.0, dd[0] + c_term + a + b), std::max(dd[1] + c_term + a + c, dd[2] + c_term + b + c));
  return row / mass + couplings * inv_sqrt_mass;
}
}  // namespace

// Per cell, in the serial pass's order (its active force, its edges, its simplices): sums F_i
// into force_ (with update.rows also the bound's row sum R_i into row_), then updates the cell:
// closes a sub-step of length update.close (second half kick, then damping) and opens one of
// length update.open (first half kick, then drift); 0 skips either. The forces are read at x_
// and the drifted positions written to x_next_ (the other cells still read x_); a chunk writes
// only its own cells' state.
//
// Each cell gathers its springs from its incidence (the edge's factor from either end is the
// same bits). The simplices differ by dimension. In 2D a cell gathers them too, through face_.
// In 3D the chunks are kVisitChunkCells cells and each visits its simplices (those with a
// corner in it, increasing: simplex_lists()) once: the volume, its factor and the four corners'
// gradients from four positions (with rows also its parts of the bounds), added to the corners
// in the chunk, instead of each corner gathering its face's three (a tetrahedron is visited by
// each chunk it has a corner in, 1.15 times at 10^5 cells, against four times per corner). A
// cell's sum is the same either way: its edges in increasing order, then its simplices in
// increasing order.
template <int Dim>
void Physics<Dim>::cell_pass(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                             const Incidence& incidence, const Params& params, const CellUpdate& update) {
  constexpr int C = Dim + 1;
  const std::size_t n = bodies.mass.size();
  if (update.rows) {
    row_.resize(n);
    if constexpr (Dim == 3) block_.resize(n), coincident_.resize(n);
  }
  const bool active = !bodies.active_force[0].empty();
  // (Without springs, kd = 0, their part of the block bound is zero: c = 0, not 0 · ∞.)
  const double edge_row = kEdgeCurvature * params.kd, two_kd = 2 * params.kd, inv_two_kd = two_kd > 0 ? 1 / two_kd : 0.0;
  const double two_kv = 2 * params.kv;
  const std::size_t chunk_cells = Dim == 3 ? kVisitChunkCells : kChunkCells;
  for_chunks(runner, chunk_count(n, chunk_cells), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n, chunk_cells);
    const std::int32_t* edge_start = incidence.edge_start.data();
    const std::int32_t* other = other_.data();
    const std::int32_t* simplex_start = incidence.simplex_start.data();
    const std::int32_t* corner_items = incidence.simplices.data();
    const double* radius = bodies.radius.data();
    const double* simplex_scale = simplex_scale_.data();
    const double* inv_sqrt_mass = inv_sqrt_mass_.data();
    const double* x = x_.data();
    double* x_next = x_next_.data();
    // 3D: per cell of the chunk its sums (force, and with rows R_i and the simplices' part of B_i)
    // together while the chunk's tetrahedra add to them.
    constexpr std::size_t kSums = 5;
    thread_local std::vector<double> chunk_sums;
    if (Dim == 3 && chunk_sums.size() < chunk_cells * kSums) chunk_sums.resize(chunk_cells * kSums);
    double* sums = chunk_sums.data();
    // The closing and opening of cell i's sub-steps from its force f (see CellUpdate).
    auto update_cell = [&](std::size_t i, const double* f) {
      // One reciprocal per cell (open_pass() divides: the kicks may differ in the last bit).
      const double inv_m = 1 / bodies.mass[i];
      for (int k = 0; k < Dim; ++k) {
        double v = bodies.velocity[k][i];
        double xk = x[i * Dim + k];
        if (update.close > 0) v = (v + 0.5 * update.close * f[k] * inv_m) * update.damp;
        if (update.open > 0) {
          v += 0.5 * update.open * f[k] * inv_m;
          xk += update.open * v;
        }
        bodies.velocity[k][i] = v;
        x_next[i * Dim + k] = xk;
      }
    };
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const double* xi = x + i * Dim;
      double f[Dim];
      for (int k = 0; k < Dim; ++k) f[k] = active ? bodies.active_force[k][i] : 0.0;
      // 3D with update.rows: the springs' part of the block bound's row (spring_block()).
      double dd[6] = {}, spring_c = 0, couplings = 0;
      bool coincident = false;
      for (std::int32_t j = edge_start[i]; j < edge_start[i + 1]; ++j) {
        const std::size_t o = static_cast<std::size_t>(other[j]);
        const double* xo = x + o * Dim;
        // The edge's factor 2kd (|e| − (r_a + r_b)) / |e|, from either end the same bits (the
        // difference only changes sign; sums commute). Its force on the first cell is that
        // times (second − first); on the second cell minus that, which is exactly factor ×
        // (first − second): factor (x_other − x_i) either way.
        double d[Dim], length2 = 0;
        for (int k = 0; k < Dim; ++k) {
          d[k] = xo[k] - xi[k];
          length2 += d[k] * d[k];
        }
        const double length = std::sqrt(length2);
        // Coincident cells have no direction to push along: no force.
        const double scale = length > 0 ? two_kd * (length - (radius[i] + radius[o])) / length : 0.0;
        for (int k = 0; k < Dim; ++k) f[k] += scale * d[k];
        if constexpr (Dim == 3) {
          if (update.rows) {
            // The spring's blocks (see spring_block()): c = 1 − L0/|e| = scale / 2kd, and the
            // coefficient of d dᵀ in K is 2kd (1 − c) / |e|² = (2kd − scale) / |e|².
            const double c = scale * inv_two_kd;
            const double along = (two_kd - scale) / length2;
            coincident |= !(length2 > 0);
            spring_c += c;
            dd[0] += along * d[0] * d[0], dd[1] += along * d[1] * d[1], dd[2] += along * d[2] * d[2];
            dd[3] += along * d[0] * d[1], dd[4] += along * d[0] * d[2], dd[5] += along * d[1] * d[2];
            couplings += std::max(1.0, std::abs(c)) * inv_sqrt_mass[o];
          }
        }
      }
      double rows = 0;
      if (update.rows)
        for (std::int32_t j = edge_start[i]; j < edge_start[i + 1]; ++j) rows += edge_row;  // as the serial pass sums
      if constexpr (Dim == 3) {
        // The simplices follow in the chunk's pass over them: the sums so far, per cell.
        double* a = sums + (i - r.begin) * kSums;
        for (int k = 0; k < Dim; ++k) a[k] = f[k];
        if (update.rows) {
          a[3] = rows;
          a[4] = 0;  // the simplices' part of B_i
          block_[i] = spring_block(dd, two_kd * spring_c, two_kd * couplings, bodies.mass[i], inv_sqrt_mass[i]);
          coincident_[i] = coincident;
        }
      } else {
        for (std::int32_t j = simplex_start[i]; j < simplex_start[i + 1]; ++j) {
          const std::int32_t* q = face_[static_cast<std::size_t>(j)].data();  // the next two corners and the triangle, see prepare()
          const std::size_t s = static_cast<std::size_t>(q[2]);
          const double* b = x + static_cast<std::size_t>(q[0]) * 2;
          const double* c = x + static_cast<std::size_t>(q[1]) * 2;
          const double g[2] = {0.5 * (b[1] - c[1]), 0.5 * (c[0] - b[0])};
          const double scale = simplex_scale[s];
          for (int k = 0; k < Dim; ++k) f[k] += scale * g[k];
        }
        if (update.rows) {
          for (std::int32_t j = simplex_start[i]; j < simplex_start[i + 1]; ++j)
            rows += simplex_row_[static_cast<std::size_t>(corner_items[j]) / C];
          row_[i] = rows;
        }
        for (int k = 0; k < Dim; ++k) force_[k][i] = f[k];
        update_cell(i, f);
      }
    }
    if constexpr (Dim == 3) {
      // The chunk's tetrahedra, increasing: each one's factor −2kv (vol − vol*) / 6 (the volume in
      // measure()'s operations) and its corners' 6 ∂vol/∂p_v (kFace's), added to the corners in
      // the chunk.
      const std::size_t begin = r.begin, cells = r.end - r.begin;
      for (std::int32_t j = chunk_simplex_start_[chunk]; j < chunk_simplex_start_[chunk + 1]; ++j) {
        const std::size_t s = static_cast<std::size_t>(chunk_simplices_[static_cast<std::size_t>(j)]);
        const auto& t = connectivity.simplices[s];
        const double* p0 = x + static_cast<std::size_t>(t[0]) * 3;
        const double* p1 = x + static_cast<std::size_t>(t[1]) * 3;
        const double* p2 = x + static_cast<std::size_t>(t[2]) * 3;
        const double* p3 = x + static_cast<std::size_t>(t[3]) * 3;
        const double b[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        const double c[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        const double d[3] = {p3[0] - p0[0], p3[1] - p0[1], p3[2] - p0[2]};
        const double u[3] = {p3[0] - p1[0], p3[1] - p1[1], p3[2] - p1[2]};
        const double w[3] = {p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]};
        // kFace: (p3−p1)×(p2−p1), (p2−p0)×(p3−p0), (p3−p0)×(p1−p0), (p1−p0)×(p2−p0).
        const double g[4][3] = {{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]},
                                {c[1] * d[2] - c[2] * d[1], c[2] * d[0] - c[0] * d[2], c[0] * d[1] - c[1] * d[0]},
                                {d[1] * b[2] - d[2] * b[1], d[2] * b[0] - d[0] * b[2], d[0] * b[1] - d[1] * b[0]},
                                {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]}};
        const double value = (b[0] * g[1][0] + b[1] * g[1][1] + b[2] * g[1][2]) / 6;
        const double scale = -two_kv * (value - rest_[s]) / 6;
        // With rows, the tetrahedron's parts of the bounds (tet_rows(); a tetrahedron in several
        // chunks computes them in each: measured as fast as one pass that stores them per
        // tetrahedron for the chunks to read, without those 23 MB at 10^5 cells).
        double row = 0, parts[4];
        if (update.rows) {
          const double* p[4] = {p0, p1, p2, p3};
          const double ism[4] = {inv_sqrt_mass[t[0]], inv_sqrt_mass[t[1]], inv_sqrt_mass[t[2]], inv_sqrt_mass[t[3]]};
          row = tet_rows(p, value - rest_[s], params.kv, ism, parts);
        }
        for (int v = 0; v < 4; ++v) {
          const std::size_t local = static_cast<std::size_t>(t[v]) - begin;
          if (local >= cells) continue;  // another chunk's cell (unsigned: also those below)
          double* a = sums + local * kSums;
          a[0] += scale * g[v][0];
          a[1] += scale * g[v][1];
          a[2] += scale * g[v][2];
          if (update.rows) {
            a[3] += row;
            a[4] += parts[v];
          }
        }
      }
      for (std::size_t i = r.begin; i < r.end; ++i) {
        const double* a = sums + (i - r.begin) * kSums;
        if (update.rows) {
          row_[i] = a[3];
          block_[i] = coincident_[i] ? std::numeric_limits<double>::infinity() : (1 + 1e-9) * (block_[i] + a[4]);
        }
        for (int k = 0; k < 3; ++k) force_[k][i] = a[k];
        update_cell(i, a);
      }
    }
  });
  x_.swap(x_next_);
}

// From the forces of the last cell pass: the pending sub-step's closing half kick and damping
// (close > 0), then the next one's half kick and drift (open > 0).
template <int Dim>
void Physics<Dim>::open_pass(const Bodies<Dim>& bodies, double close, double damp, double open) {
  const std::size_t n = bodies.mass.size();
  for_chunks(runner, chunk_count(n), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    for (int k = 0; k < Dim; ++k) {
      double* v = bodies.velocity[k].data();
      const double* f = force_[k].data();
      for (std::size_t i = r.begin; i < r.end; ++i) {
        double vi = v[i];
        if (close > 0) vi = (vi + 0.5 * close * f[i] / bodies.mass[i]) * damp;
        if (open > 0) {
          vi += 0.5 * open * f[i] / bodies.mass[i];
          x_[i * Dim + k] += open * vi;
        }
        v[i] = vi;
      }
    }
  });
}

// 3D: per chunk of kVisitChunkCells cells the simplices with a corner in it, in increasing
// order (the cell pass's visits; chunk_lists()).
template <int Dim>
void Physics<Dim>::simplex_lists(const Connectivity<Dim>& connectivity, std::size_t n) {
  chunk_lists<Dim + 1>(runner, connectivity.simplices, n, kVisitChunkCells, list_counts_, chunk_simplex_start_,
                       chunk_simplices_);
  lists_cells_ = n;
}

// The step's arrays for the bodies and connectivity: forces, preferred measures, incidence,
// interleaved positions.
template <int Dim>
void Physics<Dim>::prepare(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, bool same_lists) {
  const std::size_t n = bodies.mass.size();
  for (int k = 0; k < Dim; ++k) force_[k].resize(n);
  // The preferred measures, recomputed only for simplices whose corners' radii changed since the
  // last call (rest_measure() is a function of them alone: the same values).
  {
    constexpr int C = Dim + 1;
    const std::size_t simplices = connectivity.simplices.size();
    const std::span<const std::int32_t> keys = connectivity.simplex_keys;
    const bool keyed = keys.size() == simplices && simplices > 0;
    std::size_t entries = simplices;
    if (keyed) entries = static_cast<std::size_t>(*std::max_element(keys.begin(), keys.end())) + 1;
    rest_.resize(simplices);
    // The cache, per key (or per position in the list): new entries have NaN radii, never
    // equal. Switching between keyed and unkeyed lists starts over.
    if (keyed != rest_keyed_) rest_radii_.clear();
    rest_keyed_ = keyed;
    rest_cache_.resize(entries);
    rest_radii_.resize(entries * C, std::numeric_limits<double>::quiet_NaN());
    for_chunks(runner, chunk_count(simplices), [&](std::size_t chunk) {
      const ChunkRange r = chunk_range(chunk, simplices);
      for (std::size_t s = r.begin; s < r.end; ++s) {
        const auto& simplex = connectivity.simplices[s];
        const std::size_t at = keyed ? static_cast<std::size_t>(keys[s]) : s;  // distinct for distinct s
        double* key = rest_radii_.data() + at * C;
        bool same = true;
        for (int v = 0; v < C; ++v) same = same && key[v] == bodies.radius[simplex[v]];
        if (!same) {
          for (int v = 0; v < C; ++v) key[v] = bodies.radius[simplex[v]];
          rest_cache_[at] = rest_measure<Dim>(bodies, simplex);
        }
        rest_[s] = rest_cache_[at];
      }
    });
  }
  const Incidence inc = incidence(connectivity, n);
  inc_ = inc;
  // The positions interleaved (one cache line per cell for the element gathers), twice: the cell
  // pass reads one and writes the other. Unless the lists are the last step's (Connectivity::
  // version), each edge incidence's other cell and each simplex incidence's face.
  x_.resize(n * Dim);
  x_next_.resize(n * Dim);
  inv_sqrt_mass_.resize(n);
  const bool given = connectivity.edge_others.size() == inc.edges.size();
  const bool others = !given && !(same_lists && edge_other_.size() == inc.edges.size());
  if (others) edge_other_.resize(inc.edges.size());
  if (given) edge_other_.clear();  // (not these lists': a later call without them gathers anew)
  if constexpr (Dim == 2) face_.resize(inc.simplices.size());
  if (Dim == 3 && !same_lists) simplex_lists(connectivity, n);
  for_chunks(runner, chunk_count(n), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      for (int k = 0; k < Dim; ++k) x_[i * Dim + k] = bodies.position[k][i];
      inv_sqrt_mass_[i] = 1 / std::sqrt(bodies.mass[i]);
      for (std::int32_t j = inc.edge_start[i]; j < inc.edge_start[i + 1] && others; ++j) {
        const std::int32_t item = inc.edges[static_cast<std::size_t>(j)];
        edge_other_[static_cast<std::size_t>(j)] = connectivity.edges[static_cast<std::size_t>(item >> 1)][1 - (item & 1)];
      }
      if (same_lists || Dim == 3) continue;
      for (std::int32_t j = inc.simplex_start[i]; j < inc.simplex_start[i + 1]; ++j) {
        const auto corner = static_cast<std::size_t>(inc.simplices[static_cast<std::size_t>(j)]);
        const auto& t = connectivity.simplices[corner / (Dim + 1)];
        const std::size_t v = corner % 3;
        face_[static_cast<std::size_t>(j)] = {t[(v + 1) % 3], t[(v + 2) % 3], static_cast<std::int32_t>(corner / 3)};
      }
    }
  });
  other_ = given ? connectivity.edge_others : std::span<const std::int32_t>(edge_other_);
}

// λ_max(M⁻¹H) bounded from the last rows pass: the per-element row sums' max_i R_i / m_i, in 3D
// also the block Gershgorin bound max_i B_i, the smaller of the two.
template <int Dim>
double Physics<Dim>::bound(const Bodies<Dim>& bodies) const {
  double lambda = bound_of_rows<Dim>(bodies, row_);
  if constexpr (Dim == 3) {
    double blocks = 0;
    for (double b : block_)
      if (!(b <= blocks)) blocks = b;  // a NaN row makes the maximum NaN (std::max would drop it)
    if (blocks < lambda) lambda = blocks;  // (NaN-safe: a NaN block bound is never taken)
  }
  return lambda;
}

// Whether the lists are the last call's (Connectivity::version) and its per-incidence tables are
// there for this many cells: prepare() may keep them.
template <int Dim>
bool Physics<Dim>::same_lists(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity) const {
  const bool tables = Dim == 2 ? face_.size() == inc_.simplices.size() : lists_cells_ == bodies.mass.size();
  return connectivity.version != 0 && connectivity.version == last_version_ && tables && x_.size() == bodies.mass.size() * Dim;
}

template <int Dim>
StepReport Physics<Dim>::step(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                              const Params& params, double dt) {
  constexpr int kReestimateEvery = 32;  // sub-steps between stiffness bounds
  const std::size_t n = bodies.mass.size();
  StepReport report;
  report.lists_reused = same_lists(bodies, connectivity);
  prepare(bodies, connectivity, report.lists_reused);
  last_version_ = connectivity.version;
  const Incidence inc = inc_;
  const double safety = params.safety > 0 ? params.safety : Dim == 2 ? kSafety2D : kSafety3D;
  double remaining = dt;
  // A batch of sub-steps of one length h: F(x) with the stiffness bound of the same geometry,
  // which chooses h; then one light pass closes the sub-step before (the last step's, pending,
  // or the last batch's: its second half kick and damping, with these forces) and opens the
  // first (half kick, drift). Each further sub-step is two passes: the elements' forces at the
  // drifted positions, then per cell the gather, the closing half kick and damping, the next
  // half kick and drift. The batch's last closing half kick is left pending.
  while (remaining > 0 && !report.capped) {
    element_pass(connectivity, params, true);
    cell_pass(bodies, connectivity, inc, params, {true, 0, 1, 0});
    const double lambda = bound(bodies);
    const double stable = lambda > 0 ? safety / std::sqrt(lambda) : remaining;
    double count = std::ceil(remaining / stable);
    if (report.substeps + count > params.max_substeps) {
      count = std::max(1, params.max_substeps - report.substeps);
      report.capped = true;
    }
    const double h = remaining / count;
    const int batch = report.capped ? static_cast<int>(count) : std::min<int>(static_cast<int>(count), kReestimateEvery);
    const double damp = 1 / (1 + h * params.damping);
    const double left = remaining - batch * h;  // after this batch
    const bool more = !report.capped && left >= 1e-12 * dt;
    open_pass(bodies, pending_, pending_damp_, h);
    for (int s = 1; s < batch; ++s) {
      element_pass(connectivity, params, false);
      cell_pass(bodies, connectivity, inc, params, {false, h, damp, h});
    }
    pending_ = h, pending_damp_ = damp;
    report.substeps += batch;
    report.substep = h;
    remaining = more ? left : 0;
  }
  for_chunks(runner, chunk_count(n), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    for (std::size_t i = r.begin; i < r.end; ++i)
      for (int k = 0; k < Dim; ++k) bodies.position[k][i] = x_[i * Dim + k];
  });
  return report;
}

template <int Dim>
void Physics<Dim>::close(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, const Params& params) {
  if (!(pending_ > 0)) return;
  prepare(bodies, connectivity, same_lists(bodies, connectivity));
  last_version_ = connectivity.version;
  // The forces as the next step's first pass computes them (its bound aside: the same bits),
  // and the half kick as its light pass takes it.
  element_pass(connectivity, params, false);
  cell_pass(bodies, connectivity, inc_, params, {false, 0, 1, 0});
  open_pass(bodies, pending_, pending_damp_, 0);
  pending_ = 0;
}

template class Physics<2>;
template class Physics<3>;

}  // namespace sds::physics
