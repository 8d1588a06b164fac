// Forces, energy and the sub-stepped velocity-Verlet integrator for 2D and 3D complexes.
#include "physics/physics.h"

#include <algorithm>
#include <cmath>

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
void rest_measures(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, std::vector<double>& rest) {
  rest.resize(connectivity.simplices.size());
  for (std::size_t s = 0; s < rest.size(); ++s) rest[s] = rest_measure<Dim>(bodies, connectivity.simplices[s]);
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

template <int Dim>
double simplex_curvature(const Measure<Dim>& m, const std::array<Vec<Dim>, Dim + 1>& p, double excess) {
  double g2 = 0;
  for (int v = 0; v <= Dim; ++v)
    for (int k = 0; k < Dim; ++k) g2 += m.gradient[v][k] * m.gradient[v][k];
  double hessian_norm;
  if constexpr (Dim == 2) {
    hessian_norm = std::sqrt(3.0) / 2;
  } else {
    double l[4][4];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) l[i][j] = norm<3>(sub<3>(p[i], p[j]));
    hessian_norm = 0;
    for (int a = 0; a < 4; ++a) {  // face opposite a: the other three corners
      const int b = (a + 1) % 4, c = (a + 2) % 4, d = (a + 3) % 4;
      hessian_norm = std::max(hessian_norm, (l[b][c] + l[c][d] + l[b][d]) / 6);
    }
  }
  return 2 * (g2 + std::abs(excess) * hessian_norm);  // times kv
}

// Adds −∇E to force; with `row` (sized to the cells, zeroed) also accumulates the per-element
// row sums R_i above on the same geometry (one pass for both).
template <int Dim>
void elastic_forces(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, const Params& params,
                    std::span<const double> rest, std::array<std::vector<double>, Dim>& force,
                    std::vector<double>* row = nullptr) {
  for (const auto& e : connectivity.edges) {
    const Vec<Dim> d = sub<Dim>(load<Dim>(bodies.position, e[1]), load<Dim>(bodies.position, e[0]));
    const double length = norm<Dim>(d);
    const double rest_length = bodies.radius[e[0]] + bodies.radius[e[1]];
    if (row) {
      (*row)[e[0]] += kEdgeCurvature * params.kd;
      (*row)[e[1]] += kEdgeCurvature * params.kd;
    }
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
    if (row) {
      const double curvature = params.kv * simplex_curvature<Dim>(m, p, m.value - rest[s]);
      for (int v = 0; v <= Dim; ++v) (*row)[simplex[v]] += curvature;
    }
  }
}

// λ_max(M⁻¹H) <= max_i R_i / m_i, from the per-element row sums.
template <int Dim>
double bound_of_rows(const Bodies<Dim>& bodies, const std::vector<double>& row) {
  double bound = 0;
  for (std::size_t i = 0; i < row.size(); ++i) bound = std::max(bound, row[i] / bodies.mass[i]);
  return bound;
}

template <int Dim>
double stiffness(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity, const Params& params,
                 std::span<const double> rest, std::vector<double>& row) {
  row.assign(bodies.mass.size(), 0.0);
  std::array<std::vector<double>, Dim> scratch;
  for (auto& f : scratch) f.assign(bodies.mass.size(), 0.0);
  elastic_forces<Dim>(bodies, connectivity, params, rest, scratch, &row);
  return bound_of_rows<Dim>(bodies, row);
}

}  // namespace

double rest_area(double ra, double rb, double rc) {
  // Heron with sides rb+rc, ra+rc, ra+rb: s = ra+rb+rc and s − a = ra, etc.
  return std::sqrt((ra + rb + rc) * ra * rb * rc);
}

double rest_volume(const std::array<double, 6>& l) {
  // Cayley–Menger: 288 V² = det of the bordered matrix of squared distances.
  const double d01 = l[0] * l[0], d02 = l[1] * l[1], d03 = l[2] * l[2];
  const double d12 = l[3] * l[3], d13 = l[4] * l[4], d23 = l[5] * l[5];
  double m[5][5] = {{0, 1, 1, 1, 1},
                    {1, 0, d01, d02, d03},
                    {1, d01, 0, d12, d13},
                    {1, d02, d12, 0, d23},
                    {1, d03, d13, d23, 0}};
  double det = 1;  // Gaussian elimination with partial pivoting
  for (int c = 0; c < 5; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 5; ++r)
      if (std::abs(m[r][c]) > std::abs(m[pivot][c])) pivot = r;
    if (m[pivot][c] == 0) return 0;
    if (pivot != c) {
      for (int k = 0; k < 5; ++k) std::swap(m[c][k], m[pivot][k]);
      det = -det;
    }
    det *= m[c][c];
    for (int r = c + 1; r < 5; ++r) {
      const double f = m[r][c] / m[c][c];
      for (int k = c; k < 5; ++k) m[r][k] -= f * m[c][k];
    }
  }
  return det > 0 ? std::sqrt(det / 288) : 0.0;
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
                                     const Params& params) {
  std::vector<double> rest, row;
  rest_measures<Dim>(bodies, connectivity, rest);
  return stiffness<Dim>(bodies, connectivity, params, rest, row);
}

template <int Dim>
void Physics<Dim>::gathered_forces(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                                   const Params& params, std::vector<double>* row) {
  constexpr int C = Dim + 1;
  const std::size_t n = bodies.mass.size(), edges = connectivity.edges.size();
  const std::size_t simplices = connectivity.simplices.size();
  edge_force_.resize(edges * Dim);
  edge_ok_.resize(edges);
  corner_force_.resize(simplices * C * Dim);
  if (row) {
    edge_row_.resize(edges);
    corner_row_.resize(simplices * C);
    row->resize(n);
  }
  // Per edge and per simplex: exactly the terms elastic_forces() adds.
  for_chunks(runner, chunk_count(edges), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, edges);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const auto& e = connectivity.edges[i];
      const Vec<Dim> d = sub<Dim>(load<Dim>(bodies.position, e[1]), load<Dim>(bodies.position, e[0]));
      const double length = norm<Dim>(d);
      const double rest_length = bodies.radius[e[0]] + bodies.radius[e[1]];
      if (row) edge_row_[i] = kEdgeCurvature * params.kd;
      edge_ok_[i] = length > 0;
      const double scale = length > 0 ? 2 * params.kd * (length - rest_length) / length : 0.0;
      for (int k = 0; k < Dim; ++k) edge_force_[i * Dim + k] = scale * d[k];
    }
  });
  for_chunks(runner, chunk_count(simplices), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, simplices);
    for (std::size_t s = r.begin; s < r.end; ++s) {
      const auto& simplex = connectivity.simplices[s];
      const auto p = corners<Dim>(bodies, simplex);
      const Measure<Dim> m = measure(p);
      const double scale = -2 * params.kv * (m.value - rest_[s]);
      for (int v = 0; v < C; ++v)
        for (int k = 0; k < Dim; ++k) corner_force_[(s * C + v) * Dim + k] = scale * m.gradient[v][k];
      if (row) {
        const double curvature = params.kv * simplex_curvature<Dim>(m, p, m.value - rest_[s]);
        for (int v = 0; v < C; ++v) corner_row_[s * C + v] = curvature;
      }
    }
  });
  // Per cell, in the serial pass's order: the active force, its edges, its simplices.
  for_chunks(runner, chunk_count(n), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      double f[Dim], rows = 0;
      for (int k = 0; k < Dim; ++k) f[k] = bodies.active_force[k].empty() ? 0.0 : bodies.active_force[k][i];
      for (std::int32_t j = connectivity.cell_edge_start[i]; j < connectivity.cell_edge_start[i + 1]; ++j) {
        const std::int32_t item = connectivity.cell_edges[static_cast<std::size_t>(j)];
        const auto e = static_cast<std::size_t>(item >> 1);
        if (row) rows += edge_row_[e];
        if (!edge_ok_[e]) continue;
        for (int k = 0; k < Dim; ++k) {
          if (item & 1)
            f[k] -= edge_force_[e * Dim + k];
          else
            f[k] += edge_force_[e * Dim + k];
        }
      }
      for (std::int32_t j = connectivity.cell_simplex_start[i]; j < connectivity.cell_simplex_start[i + 1]; ++j) {
        const auto corner = static_cast<std::size_t>(connectivity.cell_simplices[static_cast<std::size_t>(j)]);
        for (int k = 0; k < Dim; ++k) f[k] += corner_force_[corner * Dim + k];
        if (row) rows += corner_row_[corner];
      }
      for (int k = 0; k < Dim; ++k) force_[k][i] = f[k];
      if (row) (*row)[i] = rows;
    }
  });
}

template <int Dim>
void Physics<Dim>::total_forces(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                                const Params& params, std::vector<double>* row) {
  const std::size_t n = bodies.mass.size();
  if (runner != nullptr && !connectivity.cell_edge_start.empty() && !connectivity.cell_simplex_start.empty()) {
    for (int k = 0; k < Dim; ++k) force_[k].resize(n);
    gathered_forces(bodies, connectivity, params, row);
    return;
  }
  for (int k = 0; k < Dim; ++k) {
    if (bodies.active_force[k].empty())
      force_[k].assign(n, 0.0);
    else
      force_[k].assign(bodies.active_force[k].begin(), bodies.active_force[k].end());
  }
  if (row) row->assign(n, 0.0);
  elastic_forces<Dim>(bodies, connectivity, params, rest_, force_, row);
}

template <int Dim>
StepReport Physics<Dim>::step(const Bodies<Dim>& bodies, const Connectivity<Dim>& connectivity,
                              const Params& params, double dt) {
  constexpr int kReestimateEvery = 32;  // sub-steps between stiffness bounds
  const std::size_t n = bodies.mass.size();
  rest_measures<Dim>(bodies, connectivity, rest_);
  // F(x) at the start, with the stiffness bound of the same geometry; then F is carried from
  // sub-step to sub-step, and the bound is taken again with the forces every few sub-steps.
  total_forces(bodies, connectivity, params, &row_);
  bool bound_fresh = true;
  StepReport report;
  double remaining = dt;
  while (remaining > 0 && !report.capped) {
    if (!bound_fresh) total_forces(bodies, connectivity, params, &row_);  // same positions: same forces
    bound_fresh = false;
    const double lambda = bound_of_rows<Dim>(bodies, row_);
    const double stable = lambda > 0 ? params.safety / std::sqrt(lambda) : remaining;
    double count = std::ceil(remaining / stable);
    if (report.substeps + count > params.max_substeps) {
      count = std::max(1, params.max_substeps - report.substeps);
      report.capped = true;
    }
    const double h = remaining / count;
    const int batch = report.capped ? static_cast<int>(count) : std::min<int>(static_cast<int>(count), kReestimateEvery);
    const double damp = 1 / (1 + h * params.damping);
    for (int s = 0; s < batch; ++s) {
      for_chunks(runner, chunk_count(n), [&](std::size_t chunk) {  // half kick, drift
        const ChunkRange r = chunk_range(chunk, n);
        for (int k = 0; k < Dim; ++k) {
          double* x = bodies.position[k].data();
          double* v = bodies.velocity[k].data();
          const double* f = force_[k].data();
          for (std::size_t i = r.begin; i < r.end; ++i) {
            v[i] += 0.5 * h * f[i] / bodies.mass[i];
            x[i] += h * v[i];
          }
        }
      });
      total_forces(bodies, connectivity, params);
      for_chunks(runner, chunk_count(n), [&](std::size_t chunk) {  // half kick, then damping (only ever removes kinetic energy)
        const ChunkRange r = chunk_range(chunk, n);
        for (int k = 0; k < Dim; ++k) {
          double* v = bodies.velocity[k].data();
          const double* f = force_[k].data();
          for (std::size_t i = r.begin; i < r.end; ++i) v[i] = (v[i] + 0.5 * h * f[i] / bodies.mass[i]) * damp;
        }
      });
    }
    report.substeps += batch;
    report.substep = h;
    remaining -= batch * h;
    if (remaining < 1e-12 * dt) remaining = 0;
  }
  return report;
}

template class Physics<2>;
template class Physics<3>;

}  // namespace sds::physics
