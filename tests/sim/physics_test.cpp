// Physics (spec §5 step 5): forces are the gradient of the energy, perturbed meshes relax to
// rest lengths and areas, damping never adds energy, stiff or long steps stay stable, and
// active forces move the organism.
#include <catch2/catch.hpp>

#include "meshes.h"
#include "physics/physics.h"
#include "sim/thread_pool.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>

using namespace sds;
using physics::Params;
using physics::Physics;

namespace {

// A 2D organism: the mesh plus the per-cell arrays the physics reads and writes.
struct Organism2 {
  test::Mesh2 mesh;
  std::vector<double> vx, vy, mass, radius, fx, fy;

  explicit Organism2(test::Mesh2 m, double r) : mesh(std::move(m)) {
    const std::size_t n = mesh.x.size();
    vx.assign(n, 0);
    vy.assign(n, 0);
    mass.assign(n, 1);
    radius.assign(n, r);
  }
  physics::Bodies<2> bodies() {
    return {{mesh.x, mesh.y}, {vx, vy}, mass, radius, {std::span<const double>(fx), std::span<const double>(fy)}};
  }
  physics::Connectivity<2> connectivity() const { return {mesh.edges, mesh.triangles}; }
  void perturb(double amount, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-amount, amount);
    for (std::size_t i = 0; i < mesh.x.size(); ++i) {
      mesh.x[i] += u(rng);
      mesh.y[i] += u(rng);
    }
  }
  double centroid_x() const { return mean(mesh.x); }
  double centroid_y() const { return mean(mesh.y); }
  static double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / v.size();
  }
};

// Largest relative deviation of edge lengths from r_a + r_b and of areas from the rest area.
std::pair<double, double> residuals(const Organism2& o) {
  double edge = 0, area = 0;
  for (const auto& e : o.mesh.edges) {
    const double l = std::hypot(o.mesh.x[e[1]] - o.mesh.x[e[0]], o.mesh.y[e[1]] - o.mesh.y[e[0]]);
    const double rest = o.radius[e[0]] + o.radius[e[1]];
    edge = std::max(edge, std::abs(l - rest) / rest);
  }
  for (const auto& t : o.mesh.triangles) {
    const auto& x = o.mesh.x;
    const auto& y = o.mesh.y;
    const double a = 0.5 * ((x[t[1]] - x[t[0]]) * (y[t[2]] - y[t[0]]) - (y[t[1]] - y[t[0]]) * (x[t[2]] - x[t[0]]));
    const double rest = physics::rest_area(o.radius[t[0]], o.radius[t[1]], o.radius[t[2]]);
    area = std::max(area, std::abs(a - rest) / rest);
  }
  return {edge, area};
}

}  // namespace

TEST_CASE("Rest measures: Heron and Cayley-Menger", "[sim][physics]") {
  CHECK(physics::rest_area(1, 1, 1) == Approx(std::sqrt(3.0)));  // equilateral, side 2
  CHECK(physics::rest_area(1, 2, 3) == Approx(std::sqrt(6.0 * 6.0)));
  const double s = 2;  // regular tetrahedron of side 2: s³ / (6√2)
  CHECK(physics::rest_volume({s, s, s, s, s, s}) == Approx(s * s * s / (6 * std::sqrt(2.0))));
  // the corner of a unit cube: edges 1, 1, 1 at the corner and √2 across
  CHECK(physics::rest_volume({1, 1, 1, std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0)}) == Approx(1.0 / 6));
  // Random tetrahedra: the edge lengths of corners placed at random give back |det| / 6, and the
  // tangent spheres' tetrahedra (edges r_a + r_b, as the step asks) the Cayley–Menger determinant
  // by Eigen's LU.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), radius(0.05, 2);
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Vector3d p[4];
    for (auto& q : p) q = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const auto d = [&](int a, int b) { return (p[a] - p[b]).norm(); };
    const double volume = std::abs((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0]))) / 6;
    const std::array<double, 6> l = {d(0, 1), d(0, 2), d(0, 3), d(1, 2), d(1, 3), d(2, 3)};
    INFO("trial " << trial);
    CHECK(physics::rest_volume(l) == Approx(volume).epsilon(1e-9).margin(1e-12));
    double r[4];
    for (double& x : r) x = radius(rng);
    const std::array<double, 6> t = {r[0] + r[1], r[0] + r[2], r[0] + r[3], r[1] + r[2], r[1] + r[3], r[2] + r[3]};
    Eigen::Matrix<double, 5, 5> cm;
    cm << 0, 1, 1, 1, 1, 1, 0, t[0] * t[0], t[1] * t[1], t[2] * t[2], 1, t[0] * t[0], 0, t[3] * t[3], t[4] * t[4], 1,
        t[1] * t[1], t[3] * t[3], 0, t[5] * t[5], 1, t[2] * t[2], t[4] * t[4], t[5] * t[5], 0;
    // (A small sphere among three large ones may not reach all three: no tetrahedron, volume 0.)
    const double det = cm.determinant();
    CHECK(physics::rest_volume(t) == Approx(det > 0 ? std::sqrt(det / 288) : 0.0).epsilon(1e-10).margin(1e-12));
  }
  // Lengths no tetrahedron has (a triangle inequality fails): 0.
  CHECK(physics::rest_volume({1, 1, 3, 1, 1, 1}) == 0);
}

TEST_CASE("Elastic forces are minus the energy gradient (2D and 3D)", "[sim][physics]") {
  Params params;
  params.kd = 1.3;
  params.kv = 0.7;
  {
    Organism2 o(test::grid(5, 4, 1.0, 0.3, 8), 0.45);
    o.perturb(0.1, 3);
    std::array<std::vector<double>, 2> f{std::vector<double>(o.mesh.size()), std::vector<double>(o.mesh.size())};
    Physics<2>::add_elastic_forces(o.bodies(), o.connectivity(), params, f);
    const double eps = 1e-6;
    for (int i = 0; i < o.mesh.size(); ++i)
      for (int k = 0; k < 2; ++k) {
        double& c = k == 0 ? o.mesh.x[i] : o.mesh.y[i];
        const double c0 = c;
        c = c0 + eps;
        const double ep = Physics<2>::energy(o.bodies(), o.connectivity(), params).elastic();
        c = c0 - eps;
        const double em = Physics<2>::energy(o.bodies(), o.connectivity(), params).elastic();
        c = c0;
        CHECK(f[k][i] == Approx(-(ep - em) / (2 * eps)).margin(1e-6));
      }
  }
  {
    test::Mesh3 m = test::cube_grid(3, 3, 2, 1.0, 0.2, 5);
    const std::size_t n = m.x.size();
    std::vector<double> vx(n), vy(n), vz(n), mass(n, 1), radius(n, 0.6);
    std::vector<std::array<std::int32_t, 2>> edges;
    for (const auto& t : m.tetrahedra)
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) edges.push_back({std::min(t[a], t[b]), std::max(t[a], t[b])});
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    physics::Bodies<3> bodies{{m.x, m.y, m.z}, {vx, vy, vz}, mass, radius, {}};
    physics::Connectivity<3> conn{edges, m.tetrahedra};
    std::array<std::vector<double>, 3> f{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
    Physics<3>::add_elastic_forces(bodies, conn, params, f);
    const double eps = 1e-6;
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        double& c = k == 0 ? m.x[i] : k == 1 ? m.y[i] : m.z[i];
        const double c0 = c;
        c = c0 + eps;
        const double ep = Physics<3>::energy(bodies, conn, params).elastic();
        c = c0 - eps;
        const double em = Physics<3>::energy(bodies, conn, params).elastic();
        c = c0;
        CHECK(f[k][i] == Approx(-(ep - em) / (2 * eps)).margin(1e-6));
      }
  }
}

TEST_CASE("A perturbed lattice relaxes to rest lengths and areas", "[sim][physics]") {
  Organism2 o(test::lattice(10, 10, 2.0), 1.0);
  for (const auto& t : o.mesh.triangles) {  // the fixture is counter-clockwise
    const auto& x = o.mesh.x;
    const auto& y = o.mesh.y;
    REQUIRE((x[t[1]] - x[t[0]]) * (y[t[2]] - y[t[0]]) - (y[t[1]] - y[t[0]]) * (x[t[2]] - x[t[0]]) > 0);
  }
  o.perturb(0.3, 17);
  const auto [edge0, area0] = residuals(o);
  Params params{.kd = 1, .kv = 1, .damping = 2};
  Physics<2> physics;
  for (int step = 0; step < 400; ++step) physics.step(o.bodies(), o.connectivity(), params, 0.25);
  const auto [edge, area] = residuals(o);
  const double energy = Physics<2>::energy(o.bodies(), o.connectivity(), params).total();
  std::printf("[physics] relaxation: max edge residual %.3g -> %.3g, max area residual %.3g -> %.3g, energy %.3g\n",
              edge0, edge, area0, area, energy);
  CHECK(edge < 1e-6);
  CHECK(area < 1e-6);
}

TEST_CASE("Elastic plus kinetic energy never increases under damping", "[sim][physics]") {
  for (double damping : {0.1, 1.0, 10.0}) {
    Organism2 o(test::lattice(9, 8, 2.0), 1.0);
    o.perturb(0.5, 23);
    Params params{.kd = 2, .kv = 0.5, .damping = damping};
    Physics<2> physics;
    double previous = Physics<2>::energy(o.bodies(), o.connectivity(), params).total();
    const double initial = previous;
    double worst_rise = 0;  // largest relative rise of the energy over one step
    for (int step = 0; step < 600; ++step) {
      physics.step(o.bodies(), o.connectivity(), params, 0.1);
      physics.close(o.bodies(), o.connectivity(), params);  // velocities synchronous (the same path on)
      const double energy = Physics<2>::energy(o.bodies(), o.connectivity(), params).total();
      worst_rise = std::max(worst_rise, (energy - previous) / initial);
      previous = energy;
    }
    std::printf("[physics] damping %.1f: energy %.4g -> %.3g, worst one-step rise %.3g of the initial\n", damping,
                initial, previous, worst_rise);
    CHECK(worst_rise <= 1e-9);
    CHECK(previous < 1e-2 * initial);
  }
}

TEST_CASE("Huge stiffness or a huge dt does not blow up (sub-steps)", "[sim][physics]") {
  struct Case {
    double k, dt;
    int steps;
  };
  for (Case c : {Case{1e8, 0.05, 2}, Case{1.0, 1e3, 2}}) {
    Organism2 o(test::lattice(8, 8, 2.0), 1.0);
    o.perturb(0.3, 29);
    Params params{.kd = c.k, .kv = c.k, .damping = 1};
    Physics<2> physics;
    const double initial = Physics<2>::energy(o.bodies(), o.connectivity(), params).elastic();
    physics::StepReport report;
    for (int step = 0; step < c.steps; ++step) report = physics.step(o.bodies(), o.connectivity(), params, c.dt);
    physics.close(o.bodies(), o.connectivity(), params);
    const physics::Energy energy = Physics<2>::energy(o.bodies(), o.connectivity(), params);
    std::printf("[physics] k %.0e dt %.0e: %d sub-steps per step (h %.3g), energy %.3g -> %.3g\n", c.k, c.dt,
                report.substeps, report.substep, initial, energy.total());
    CHECK_FALSE(report.capped);
    CHECK(std::isfinite(energy.total()));
    CHECK(energy.total() <= initial);
  }
}

TEST_CASE("An active force moves the centroid in its direction", "[sim][physics]") {
  Organism2 o(test::lattice(6, 6, 2.0), 1.0);
  const double dir_x = 0.6, dir_y = -0.8;
  o.fx.assign(o.mesh.size(), 0);
  o.fy.assign(o.mesh.size(), 0);
  for (int i = 0; i < o.mesh.size(); i += 3) {  // a third of the cells pull
    o.fx[i] = 0.5 * dir_x;
    o.fy[i] = 0.5 * dir_y;
  }
  const double x0 = o.centroid_x(), y0 = o.centroid_y();
  Params params{.kd = 1, .kv = 1, .damping = 1};
  Physics<2> physics;
  for (int step = 0; step < 50; ++step) physics.step(o.bodies(), o.connectivity(), params, 0.1);
  const double dx = o.centroid_x() - x0, dy = o.centroid_y() - y0;
  const double along = dx * dir_x + dy * dir_y, across = std::abs(-dx * dir_y + dy * dir_x);
  std::printf("[physics] active force: centroid moved %.4g along, %.3g across\n", along, across);
  CHECK(along > 0.1);
  CHECK(across < 1e-9 + 1e-6 * along);
  const auto [edge, area] = residuals(o);
  CHECK(edge < 0.1);  // pulled, not torn
}

TEST_CASE("3D: a perturbed tetrahedron relaxes to its rest lengths and volume", "[sim][physics]") {
  std::vector<double> x{0, 2, 1, 1}, y{0, 0, 1.7320508075688772, 0.5773502691896257}, z{0, 0, 0, 1.632993161855452};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int i = 0; i < 4; ++i) x[i] += u(rng), y[i] += u(rng), z[i] += u(rng);
  std::vector<double> vx(4), vy(4), vz(4), mass(4, 1), radius(4, 1);
  std::vector<std::array<std::int32_t, 2>> edges{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  std::vector<std::array<std::int32_t, 4>> tets{{0, 1, 2, 3}};
  physics::Bodies<3> bodies{{x, y, z}, {vx, vy, vz}, mass, radius, {}};
  physics::Connectivity<3> conn{edges, tets};
  Params params{.kd = 1, .kv = 1, .damping = 2};
  Physics<3> physics;
  for (int step = 0; step < 300; ++step) physics.step(bodies, conn, params, 0.25);
  physics.close(bodies, conn, params);
  for (const auto& e : edges)
    CHECK(std::hypot(x[e[1]] - x[e[0]], y[e[1]] - y[e[0]], z[e[1]] - z[e[0]]) == Approx(2).epsilon(1e-6));
  CHECK(Physics<3>::energy(bodies, conn, params).total() < 1e-10);
}

namespace {

// Exact λ_max(M⁻¹H) of a small mesh: H from central differences of the analytic forces
// (forces are exactly −∇E, tested above), symmetrised, M^{-1/2} H M^{-1/2} solved densely.
template <int Dim>
double exact_stiffest(const physics::Bodies<Dim>& bodies, const physics::Connectivity<Dim>& conn,
                      const Params& params) {
  const std::size_t n = bodies.mass.size(), size = n * Dim;
  Eigen::MatrixXd h(size, size);
  const double eps = 1e-6;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) {
      std::array<std::array<std::vector<double>, Dim>, 2> f;
      for (int side = 0; side < 2; ++side) {
        for (auto& c : f[side]) c.assign(n, 0.0);
        const double x0 = bodies.position[d][i];
        bodies.position[d][i] = x0 + (side == 0 ? eps : -eps);
        Physics<Dim>::add_elastic_forces(bodies, conn, params, f[side]);
        bodies.position[d][i] = x0;
      }
      for (std::size_t j = 0; j < n; ++j)
        for (int e = 0; e < Dim; ++e)
          h(j * Dim + e, i * Dim + d) = -(f[0][e][j] - f[1][e][j]) / (2 * eps) /
                                        std::sqrt(bodies.mass[i] * bodies.mass[j]);
    }
  const Eigen::MatrixXd symmetric = 0.5 * (h + h.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(symmetric, Eigen::EigenvaluesOnly);
  return solver.eigenvalues().maxCoeff();
}

std::vector<std::array<std::int32_t, 2>> edges_of_tets(const std::vector<std::array<std::int32_t, 4>>& tets) {
  std::vector<std::array<std::int32_t, 2>> edges;
  for (const auto& t : tets)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) edges.push_back({std::min(t[a], t[b]), std::max(t[a], t[b])});
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace

TEST_CASE("The stiffness bound is above the exact stiffest mode and within a small factor of it", "[sim][physics]") {
  // Perturbed, stretched and compressed meshes with uneven masses and radii, 2D and 3D: the
  // sub-step must stay below Verlet's limit 2/sqrt(λ_max) (the bound is a true upper bound) and
  // not be needlessly short (the bound is within a factor of λ_max).
  double worst_2d = 0, worst_3d = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    {
      Organism2 o(test::lattice(5, 4, 2.0), 1.0);
      o.perturb(0.6, seed);
      const double scale = 0.7 + 0.6 * u(rng);  // < 1 compressed, > 1 stretched
      for (auto& x : o.mesh.x) x *= scale;
      for (auto& y : o.mesh.y) y *= scale;
      for (std::size_t i = 0; i < o.mass.size(); ++i) o.mass[i] = 0.5 + 1.5 * u(rng), o.radius[i] = 0.8 + 0.4 * u(rng);
      Params params{.kd = 0.2 + 3 * u(rng), .kv = 0.2 + 3 * u(rng), .damping = 1};
      const double exact = exact_stiffest<2>(o.bodies(), o.connectivity(), params);
      const double bound = Physics<2>::stiffness_bound(o.bodies(), o.connectivity(), params);
      INFO("2D seed " << seed << ": bound " << bound << ", exact " << exact);
      REQUIRE(exact > 0);
      CHECK(bound >= exact * (1 - 1e-6));
      CHECK(bound <= 4.5 * exact);  // Gershgorin's row sums were up to ~5x on these
      worst_2d = std::max(worst_2d, bound / exact);
      Physics<2> physics;  // the chosen sub-step: below the stability limit, not far below it
      const physics::StepReport report = physics.step(o.bodies(), o.connectivity(), params, 10.0);
      CHECK(report.substep * std::sqrt(exact) <= physics::kSafety2D * (1 + 1e-6));
      CHECK(report.substep * std::sqrt(exact) >= physics::kSafety2D / std::sqrt(4.5) / 1.01);
    }
    {
      test::Mesh3 m = test::cube_grid(3, 3, 3, 2.0, 0.25, seed);
      const std::size_t n = m.x.size();
      const double scale = 0.8 + 0.4 * u(rng);
      for (std::size_t i = 0; i < n; ++i) m.x[i] *= scale, m.y[i] *= scale, m.z[i] *= scale;
      std::vector<double> vx(n), vy(n), vz(n), mass(n), radius(n);
      for (std::size_t i = 0; i < n; ++i) mass[i] = 0.5 + 1.5 * u(rng), radius[i] = 0.9 + 0.2 * u(rng);
      const auto edges = edges_of_tets(m.tetrahedra);
      physics::Bodies<3> bodies{{m.x, m.y, m.z}, {vx, vy, vz}, mass, radius, {}};
      physics::Connectivity<3> conn{edges, m.tetrahedra};
      Params params{.kd = 0.2 + 3 * u(rng), .kv = 0.2 + 3 * u(rng), .damping = 1};
      const double exact = exact_stiffest<3>(bodies, conn, params);
      const double bound = Physics<3>::stiffness_bound(bodies, conn, params);
      INFO("3D seed " << seed << ": bound " << bound << ", exact " << exact);
      REQUIRE(exact > 0);
      CHECK(bound >= exact * (1 - 1e-6));
      CHECK(bound <= 6.5 * exact);
      worst_3d = std::max(worst_3d, bound / exact);
      // Light cells on compressed springs among heavy ones (as TetGen's crowded surface points):
      // the block Gershgorin bound must stay above λ_max and well below the per-element bound,
      // which charges a light cell its couplings over m_i instead of sqrt(m_i m_j).
      for (std::size_t i = 0; i < n; i += 7) mass[i] *= 0.02, radius[i] *= 0.3;
      std::vector<double> rows;
      const double light_exact = exact_stiffest<3>(bodies, conn, params);
      const double light_bound = Physics<3>::stiffness_bound(bodies, conn, params, &rows);
      double per_element = 0;
      for (std::size_t i = 0; i < n; ++i) per_element = std::max(per_element, rows[i] / mass[i]);
      INFO("3D light cells, seed " << seed << ": bound " << light_bound << ", per-element " << per_element << ", exact "
                                   << light_exact);
      CHECK(light_bound >= light_exact * (1 - 1e-6));
      CHECK(light_bound <= 0.6 * per_element);
      std::printf("[physics] light cells: bound / exact %.3g, per-element / exact %.3g\n", light_bound / light_exact,
                  per_element / light_exact);
    }
  }
  std::printf("[physics] stiffness bound / exact λ_max: worst %.3g (2D), %.3g (3D)\n", worst_2d, worst_3d);
}

TEST_CASE("The 3D stiffness bound's per-cell rows are those of the formulas, element by element", "[sim][physics]") {
  // The step computes the bound's parts in passes arranged for speed (one square root per length,
  // no division); here each part is written out as physics.h states it, per cell from Eigen
  // matrices, on perturbed, stretched and compressed blocks with light cells. The rows R_i and
  // B_i must agree to rounding: a wrong pairing of a coupling with its opposite edge, a missing
  // corner or a lost factor would move them far more.
  // Seed 5 without springs (a genome's spring = 0 is allowed): their part is zero, not NaN.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(40 + seed);
    std::uniform_real_distribution<double> u(0, 1);
    test::Mesh3 m = test::cube_grid(3, 3, 3, 2.0, 0.3, seed);
    const std::size_t n = m.x.size();
    const double scale = 0.75 + 0.5 * u(rng);
    for (std::size_t i = 0; i < n; ++i) m.x[i] *= scale, m.y[i] *= scale, m.z[i] *= scale;
    std::vector<double> vx(n), vy(n), vz(n), mass(n), radius(n);
    for (std::size_t i = 0; i < n; ++i) {
      mass[i] = 0.5 + 1.5 * u(rng), radius[i] = 0.9 + 0.2 * u(rng);
      if (i % 5 == 0) mass[i] *= 0.05, radius[i] *= 0.4;
    }
    const auto edges = edges_of_tets(m.tetrahedra);
    physics::Bodies<3> bodies{{m.x, m.y, m.z}, {vx, vy, vz}, mass, radius, {}};
    physics::Connectivity<3> conn{edges, m.tetrahedra};
    const Params params{.kd = seed == 5 ? 0.0 : 0.2 + 3 * u(rng), .kv = 0.2 + 3 * u(rng), .damping = 1};
    std::vector<double> rows, blocks;
    const double bound = Physics<3>::stiffness_bound(bodies, conn, params, &rows, &blocks);
    const auto at = [&](std::int32_t i) { return Eigen::Vector3d(m.x[i], m.y[i], m.z[i]); };
    std::vector<double> row(n, 0.0), tets(n, 0.0), off(n, 0.0);
    std::vector<Eigen::Matrix3d> diag(n, Eigen::Matrix3d::Zero());
    for (const auto& e : edges) {
      const Eigen::Vector3d d = at(e[1]) - at(e[0]);
      const Eigen::Vector3d unit = d.normalized();
      const double c = 1 - (radius[e[0]] + radius[e[1]]) / d.norm();
      const Eigen::Matrix3d k =
          2 * params.kd * (unit * unit.transpose() + c * (Eigen::Matrix3d::Identity() - unit * unit.transpose()));
      const double coupling = 2 * params.kd * std::max(1.0, std::abs(c));
      for (int side = 0; side < 2; ++side) {
        row[e[side]] += 4 * params.kd;
        diag[e[side]] += k;
        off[e[side]] += coupling / std::sqrt(mass[e[1 - side]]);
      }
    }
    for (const auto& t : m.tetrahedra) {
      Eigen::Vector3d p[4], g[4];
      for (int v = 0; v < 4; ++v) p[v] = at(t[v]);
      g[1] = (p[2] - p[0]).cross(p[3] - p[0]) / 6;
      g[2] = (p[3] - p[0]).cross(p[1] - p[0]) / 6;
      g[3] = (p[1] - p[0]).cross(p[2] - p[0]) / 6;
      g[0] = -(g[1] + g[2] + g[3]);
      const double volume = (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) / 6;
      const auto rest = [&](int a, int b) { return radius[t[a]] + radius[t[b]]; };
      const double excess =
          std::abs(volume - physics::rest_volume({rest(0, 1), rest(0, 2), rest(0, 3), rest(1, 2), rest(1, 3), rest(2, 3)}));
      double g2 = 0, perimeter = 0;
      for (int v = 0; v < 4; ++v) {
        g2 += g[v].squaredNorm();
        double face = 0;  // the face opposite v
        for (int a = 0; a < 4; ++a)
          for (int b = a + 1; b < 4; ++b)
            if (a != v && b != v) face += (p[a] - p[b]).norm();
        perimeter = std::max(perimeter, face);
      }
      for (int v = 0; v < 4; ++v) {
        row[t[v]] += 2 * params.kv * (g2 + excess * perimeter / 6);
        double part = 2 * params.kv * g[v].squaredNorm() / mass[t[v]];
        for (int w = 0; w < 4; ++w) {
          if (w == v) continue;
          int k = -1, q = -1;  // the edge opposite vw
          for (int a = 0; a < 4; ++a)
            if (a != v && a != w) (k < 0 ? k : q) = a;
          part += 2 * params.kv * (g[v].norm() * g[w].norm() + excess * (p[k] - p[q]).norm() / 6) /
                  std::sqrt(mass[t[v]] * mass[t[w]]);
        }
        tets[t[v]] += part;
      }
    }
    REQUIRE(rows.size() == n);
    REQUIRE(blocks.size() == n);
    double per_element = 0, block = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double gershgorin = 0;
      for (int a = 0; a < 3; ++a)
        gershgorin = std::max(gershgorin, std::abs(diag[i](a, 0)) + std::abs(diag[i](a, 1)) + std::abs(diag[i](a, 2)));
      const double b = gershgorin / mass[i] + off[i] / std::sqrt(mass[i]) + tets[i];
      INFO("seed " << seed << ", cell " << i);
      CHECK(rows[i] == Approx(row[i]).epsilon(1e-12));
      CHECK(blocks[i] == Approx(b).epsilon(1e-8));  // (the step's rows carry a 1e-9 margin)
      CHECK(blocks[i] >= b);
      per_element = std::max(per_element, row[i] / mass[i]);
      block = std::max(block, b);
    }
    CHECK(bound == Approx(std::min(per_element, block)).epsilon(1e-8));
  }
}

TEST_CASE("3D: chunks of cells visiting their tetrahedra give each cell the bits of its own sums, in any cell order",
          "[sim][physics]") {
  // 28 × 28 × 27 = 21,168 cells: three of the 3D cell pass's chunks (kVisitChunkCells), each visiting
  // the tetrahedra with a corner in it. The same organism with its cells renamed by a random
  // permutation (edges and tetrahedra listed in the same order, their corners renamed) puts
  // nearly every tetrahedron in several chunks, yet each cell sums the same edges and the same
  // tetrahedra in the same order (increasing): every cell must end each step with the bits of
  // its counterpart, and so must the stiffness bound's rows. Serially and on 2 and 3 threads.
  const test::Mesh3 m = test::cube_grid(28, 28, 27, 1.0, 0.2, 9);
  const std::size_t n = m.x.size();
  REQUIRE(n > 2 * kVisitChunkCells);
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::int32_t> to(n);  // cell i is cell to[i] of the renamed organism
  std::iota(to.begin(), to.end(), 0);
  std::shuffle(to.begin(), to.end(), rng);
  struct State {
    std::vector<double> x, y, z, vx, vy, vz, mass, radius, fx, fy, fz;
    std::vector<std::array<std::int32_t, 2>> edges;
    std::vector<std::array<std::int32_t, 4>> tets;
    physics::Bodies<3> bodies() {
      return {{x, y, z}, {vx, vy, vz}, mass, radius, {std::span<const double>(fx), std::span<const double>(fy), std::span<const double>(fz)}};
    }
    physics::Connectivity<3> connectivity() const { return {edges, tets}; }
  };
  State a;
  a.x = m.x, a.y = m.y, a.z = m.z;
  a.vx.assign(n, 0), a.vy.assign(n, 0), a.vz.assign(n, 0);
  a.fx.assign(n, 0), a.fy.assign(n, 0), a.fz.assign(n, 0);
  a.mass.resize(n), a.radius.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    a.mass[i] = 0.6 + u(rng), a.radius[i] = 0.45 + 0.15 * u(rng);
    if (i % 7 == 0) a.fx[i] = 0.3 * u(rng), a.fz[i] = -0.2 * u(rng);
  }
  a.edges = edges_of_tets(m.tetrahedra);
  a.tets = m.tetrahedra;
  State b;
  for (auto [from, into] : {std::pair{&a.x, &b.x}, {&a.y, &b.y}, {&a.z, &b.z}, {&a.vx, &b.vx}, {&a.vy, &b.vy},
                            {&a.vz, &b.vz}, {&a.mass, &b.mass}, {&a.radius, &b.radius}, {&a.fx, &b.fx}, {&a.fy, &b.fy},
                            {&a.fz, &b.fz}}) {
    into->resize(n);
    for (std::size_t i = 0; i < n; ++i) (*into)[static_cast<std::size_t>(to[i])] = (*from)[i];
  }
  b.edges = a.edges;
  for (auto& e : b.edges) e = {to[static_cast<std::size_t>(e[0])], to[static_cast<std::size_t>(e[1])]};
  b.tets = a.tets;
  for (auto& t : b.tets)
    for (auto& c : t) c = to[static_cast<std::size_t>(c)];
  auto same = [&](const std::vector<double>& p, const std::vector<double>& q) {
    std::size_t differ = 0;
    for (std::size_t i = 0; i < n; ++i) differ += !(p[i] == q[static_cast<std::size_t>(to[i])]);
    return differ;
  };
  const Params params{.kd = 1.5, .kv = 2, .damping = 0.8};
  std::vector<double> rows_a, rows_b, blocks_a, blocks_b;
  Physics<3>::stiffness_bound(a.bodies(), a.connectivity(), params, &rows_a, &blocks_a);
  Physics<3>::stiffness_bound(b.bodies(), b.connectivity(), params, &rows_b, &blocks_b);
  CHECK(same(rows_a, rows_b) == 0);
  CHECK(same(blocks_a, blocks_b) == 0);
  ThreadPool two(2), three(3);
  State c = a, d = b;  // a and b serially, c on 2 threads, d on 3
  Physics<3> pa, pb, pc, pd;
  pc.runner = &two;
  pd.runner = &three;
  double moved = 0;
  for (int step = 0; step < 3; ++step) {
    const physics::StepReport ra = pa.step(a.bodies(), a.connectivity(), params, 0.1);
    const physics::StepReport rb = pb.step(b.bodies(), b.connectivity(), params, 0.1);
    pc.step(c.bodies(), c.connectivity(), params, 0.1);
    pd.step(d.bodies(), d.connectivity(), params, 0.1);
    INFO("step " << step << ": " << ra.substeps << " sub-steps");
    CHECK(ra.substeps == rb.substeps);
    CHECK(ra.substep == rb.substep);
    CHECK(same(a.x, b.x) == 0);
    CHECK(same(a.y, b.y) == 0);
    CHECK(same(a.z, b.z) == 0);
    CHECK(same(a.vx, b.vx) == 0);
    CHECK(same(a.vz, b.vz) == 0);
    CHECK(c.x == a.x);
    CHECK(c.vy == a.vy);
    CHECK(d.z == b.z);
    CHECK(d.vx == b.vx);
  }
  for (std::size_t i = 0; i < n; ++i) moved = std::max(moved, std::abs(a.x[i] - m.x[i]));
  CHECK(moved > 1e-3);  // the springs and volumes did work
}

TEST_CASE("Random perturbed meshes integrate without blow-up", "[sim][physics]") {
  // Heavily perturbed 2D and 3D meshes (some simplices nearly flat), random stiffnesses, masses,
  // radii and step lengths: after the steps every value is finite and the energy has not grown.
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(100 + seed);
    std::uniform_real_distribution<double> u(0, 1);
    const double dt = std::pow(10.0, -2 + 3 * u(rng));
    Params params{.kd = std::pow(10.0, -1 + 3 * u(rng)), .kv = std::pow(10.0, -1 + 3 * u(rng)),
                  .damping = 0.1 + 3 * u(rng)};
    {
      Organism2 o(test::lattice(7, 6, 2.0), 1.0);
      o.perturb(0.8, seed);
      for (std::size_t i = 0; i < o.mass.size(); ++i) o.mass[i] = 0.3 + 2 * u(rng), o.radius[i] = 0.7 + 0.6 * u(rng);
      const double initial = Physics<2>::energy(o.bodies(), o.connectivity(), params).total();
      Physics<2> physics;
      physics::StepReport report;
      for (int step = 0; step < 20; ++step) report = physics.step(o.bodies(), o.connectivity(), params, dt);
      physics.close(o.bodies(), o.connectivity(), params);
      const double energy = Physics<2>::energy(o.bodies(), o.connectivity(), params).total();
      INFO("2D seed " << seed << " dt " << dt << " kd " << params.kd << " kv " << params.kv << ": energy "
                      << initial << " -> " << energy << ", " << report.substeps << " sub-steps");
      CHECK_FALSE(report.capped);
      CHECK(std::isfinite(energy));
      CHECK(energy <= initial * (1 + 1e-9));
    }
    {
      test::Mesh3 m = test::cube_grid(4, 3, 3, 2.0, 0.35, seed);
      const std::size_t n = m.x.size();
      std::vector<double> vx(n), vy(n), vz(n), mass(n), radius(n);
      for (std::size_t i = 0; i < n; ++i) mass[i] = 0.3 + 2 * u(rng), radius[i] = 0.8 + 0.4 * u(rng);
      const auto edges = edges_of_tets(m.tetrahedra);
      physics::Bodies<3> bodies{{m.x, m.y, m.z}, {vx, vy, vz}, mass, radius, {}};
      physics::Connectivity<3> conn{edges, m.tetrahedra};
      const double initial = Physics<3>::energy(bodies, conn, params).total();
      Physics<3> physics;
      physics::StepReport report;
      for (int step = 0; step < 20; ++step) report = physics.step(bodies, conn, params, dt);
      physics.close(bodies, conn, params);
      const double energy = Physics<3>::energy(bodies, conn, params).total();
      INFO("3D seed " << seed << " dt " << dt << ": energy " << initial << " -> " << energy << ", "
                      << report.substeps << " sub-steps");
      CHECK_FALSE(report.capped);
      CHECK(std::isfinite(energy));
      CHECK(energy <= initial * (1 + 1e-9));
    }
  }
}

TEST_CASE("A step whose lists are the last step's reuses its tables and gives the bits of one without", "[sim][physics]") {
  // Two copies of a perturbed lattice with active forces step side by side, one with a
  // Connectivity::version (the physics reuses the per-incidence tables it built from the same
  // lists), one without. Between steps the same change is made to both: a radius, a position, an
  // active force, the stiffness, or nothing. Positions and velocities must stay equal bit for
  // bit: anything kept from the last step that should not have been would part the copies.
  Organism2 a(test::lattice(9, 8, 2.0), 1.0);
  a.perturb(0.4, 31);
  a.fx.assign(a.mesh.size(), 0);
  a.fy.assign(a.mesh.size(), 0);
  for (int i = 0; i < a.mesh.size(); i += 5) a.fx[i] = 0.3, a.fy[i] = -0.2;
  Organism2 b = a;
  Params params{.kd = 2, .kv = 0.5, .damping = 0.5};
  Physics<2> with, without;
  enum Change { kNone, kRadius, kPosition, kActive, kStiffness };
  const Change plan[] = {kNone, kNone, kRadius, kNone, kPosition, kNone, kActive, kNone, kStiffness, kNone, kNone};
  int reused = 0;
  for (std::size_t step = 0; step < std::size(plan); ++step) {
    physics::Connectivity<2> versioned = a.connectivity();
    versioned.version = 7;
    const physics::StepReport ra = with.step(a.bodies(), versioned, params, 0.1);
    const physics::StepReport rb = without.step(b.bodies(), b.connectivity(), params, 0.1);
    INFO("step " << step);
    CHECK_FALSE(rb.lists_reused);
    CHECK(ra.lists_reused == (step > 0));
    reused += ra.lists_reused;
    CHECK(ra.substeps == rb.substeps);
    CHECK(a.mesh.x == b.mesh.x);
    CHECK(a.mesh.y == b.mesh.y);
    CHECK(a.vx == b.vx);
    CHECK(a.vy == b.vy);
    for (Organism2* o : {&a, &b}) {
      switch (plan[step]) {
        case kRadius: o->radius[12] *= 1.05; break;
        case kPosition: o->mesh.x[30] += 1e-3; break;
        case kActive: o->fy[7] += 0.1; break;
        case kNone: case kStiffness: break;
      }
    }
    if (plan[step] == kStiffness) params.kd *= 1.1;
  }
  CHECK(reused == 10);
  // The same in 3D, where the bound also weighs by the masses (1 / sqrt(m) is kept per cell):
  // a changed mass is a change; and new lists (another version) are not taken for the old.
  test::Mesh3 m = test::cube_grid(3, 3, 3, 2.0, 0.25, 5);
  const std::size_t n = m.x.size();
  const auto edges = edges_of_tets(m.tetrahedra);
  auto other = m.tetrahedra;  // the same tetrahedra listed in another order: other tables
  std::reverse(other.begin(), other.end());
  struct State {
    std::vector<double> x, y, z, vx, vy, vz, mass, radius;
  };
  State s3{m.x, m.y, m.z, std::vector<double>(n, 0), std::vector<double>(n, 0), std::vector<double>(n, 0),
           std::vector<double>(n, 1), std::vector<double>(n, 0.95)};
  State t3 = s3;
  Physics<3> with3, without3;
  for (int step = 0; step < 6; ++step) {
    const bool reversed = step >= 4;
    physics::Connectivity<3> versioned{edges, reversed ? other : m.tetrahedra};
    versioned.version = reversed ? 4 : 3;
    const physics::StepReport ra = with3.step({{s3.x, s3.y, s3.z}, {s3.vx, s3.vy, s3.vz}, s3.mass, s3.radius, {}},
                                              versioned, params, 0.1);
    without3.step({{t3.x, t3.y, t3.z}, {t3.vx, t3.vy, t3.vz}, t3.mass, t3.radius, {}},
                  physics::Connectivity<3>{edges, reversed ? other : m.tetrahedra}, params, 0.1);
    INFO("3D step " << step);
    CHECK(ra.lists_reused == (step > 0 && step != 4));
    CHECK(s3.x == t3.x);
    CHECK(s3.vz == t3.vz);
    if (step == 2) s3.mass[4] *= 0.5, t3.mass[4] *= 0.5;
  }
}

TEST_CASE("Edges' other cells given with the incidence give the bits of gathering them", "[sim][physics]") {
  // As the step gives them: the incidence (each cell's edges in increasing order, 2·edge + side)
  // and per incidence the edge's other cell (the sim's neighbour rows). A wrong other cell
  // would move the copies apart.
  Organism2 a(test::lattice(8, 7, 2.0), 1.0);
  a.perturb(0.4, 41);
  Organism2 b = a;
  const std::size_t n = a.mesh.x.size();
  std::vector<std::int32_t> edge_start(n + 1, 0), cell_edges, others, simplex_start(n + 1, 0), cell_simplices;
  for (const auto& e : a.mesh.edges) ++edge_start[e[0] + 1], ++edge_start[e[1] + 1];
  for (const auto& t : a.mesh.triangles)
    for (std::int32_t v : t) ++simplex_start[v + 1];
  for (std::size_t i = 0; i < n; ++i) edge_start[i + 1] += edge_start[i], simplex_start[i + 1] += simplex_start[i];
  cell_edges.resize(edge_start[n]);
  others.resize(edge_start[n]);
  cell_simplices.resize(simplex_start[n]);
  std::vector<std::int32_t> fill(edge_start.begin(), edge_start.end() - 1);
  for (std::size_t e = 0; e < a.mesh.edges.size(); ++e)
    for (int side = 0; side < 2; ++side) {
      const std::int32_t at = fill[a.mesh.edges[e][side]]++;
      cell_edges[at] = static_cast<std::int32_t>(2 * e + side);
      others[at] = a.mesh.edges[e][1 - side];
    }
  fill.assign(simplex_start.begin(), simplex_start.end() - 1);
  for (std::size_t t = 0; t < a.mesh.triangles.size(); ++t)
    for (int v = 0; v < 3; ++v) cell_simplices[fill[a.mesh.triangles[t][v]]++] = static_cast<std::int32_t>(3 * t + v);
  const Params params{.kd = 2, .kv = 0.5, .damping = 0.5};
  Physics<2> given, gathered, wrong;
  Organism2 c = a;  // given other cells that are wrong for one edge: they are read, so it parts
  std::vector<std::int32_t> swapped = others;
  swapped[0] = static_cast<std::int32_t>(n - 1);  // cell 0's first edge "to" the last cell
  REQUIRE(swapped != others);
  int moved = 0;
  for (int step = 0; step < 6; ++step) {
    physics::Connectivity<2> conn{a.mesh.edges, a.mesh.triangles, edge_start, cell_edges, simplex_start, cell_simplices};
    conn.version = 5;
    conn.edge_others = others;
    given.step(a.bodies(), conn, params, 0.1);
    gathered.step(b.bodies(), b.connectivity(), params, 0.1);
    conn.edge_others = swapped;
    wrong.step(c.bodies(), conn, params, 0.1);
    INFO("step " << step);
    CHECK(a.mesh.x == b.mesh.x);
    CHECK(a.vy == b.vy);
    moved += a.vx[5] != 0;
  }
  CHECK(moved > 0);
  CHECK(c.mesh.x != a.mesh.x);
}

TEST_CASE("Steps are velocity Verlet whose last closing half kick waits for the next step", "[sim][physics]") {
  // Copy a steps on; copy b closes the pending half kick after every step (close()): the same
  // positions to the bit after every step, and after a's own close() the same velocities too.
  // Both against velocity Verlet written out here over the same sub-steps (the reports' count
  // and length), with its closing half kick at the end of each step.
  Organism2 a(test::lattice(8, 7, 2.0), 1.0);
  a.perturb(0.4, 37);
  a.fx.assign(a.mesh.size(), 0);
  a.fy.assign(a.mesh.size(), 0);
  for (int i = 0; i < a.mesh.size(); i += 4) a.fx[i] = -0.2, a.fy[i] = 0.3;
  for (int i = 0; i < a.mesh.size(); i += 3) a.mass[i] = 0.6, a.radius[i] = 0.9;
  Organism2 b = a, ref = a;
  const Params params{.kd = 2, .kv = 0.5, .damping = 0.7};
  Physics<2> pa, pb;
  auto forces = [&](Organism2& o) {
    std::array<std::vector<double>, 2> f{o.fx, o.fy};
    Physics<2>::add_elastic_forces(o.bodies(), o.connectivity(), params, f);
    return f;
  };
  double worst = 0, scale = 0;
  for (int step = 0; step < 12; ++step) {
    const physics::StepReport ra = pa.step(a.bodies(), a.connectivity(), params, 0.1);
    CHECK(pa.pending());
    const physics::StepReport rb = pb.step(b.bodies(), b.connectivity(), params, 0.1);
    pb.close(b.bodies(), b.connectivity(), params);
    CHECK_FALSE(pb.pending());
    INFO("step " << step);
    REQUIRE(ra.substeps == rb.substeps);
    CHECK(a.mesh.x == b.mesh.x);
    CHECK(a.mesh.y == b.mesh.y);
    // The reference: every sub-step v += h/2 F/m, x += h v, v = (v + h/2 F(x)/m) / (1 + h c).
    const double h = ra.substep;
    for (int s = 0; s < ra.substeps; ++s) {
      auto f = forces(ref);
      for (std::size_t i = 0; i < ref.mesh.x.size(); ++i) {
        ref.vx[i] += 0.5 * h * f[0][i] / ref.mass[i];
        ref.vy[i] += 0.5 * h * f[1][i] / ref.mass[i];
        ref.mesh.x[i] += h * ref.vx[i];
        ref.mesh.y[i] += h * ref.vy[i];
      }
      f = forces(ref);
      for (std::size_t i = 0; i < ref.mesh.x.size(); ++i) {
        ref.vx[i] = (ref.vx[i] + 0.5 * h * f[0][i] / ref.mass[i]) / (1 + h * params.damping);
        ref.vy[i] = (ref.vy[i] + 0.5 * h * f[1][i] / ref.mass[i]) / (1 + h * params.damping);
      }
    }
    for (std::size_t i = 0; i < ref.mesh.x.size(); ++i) {
      worst = std::max({worst, std::abs(b.mesh.x[i] - ref.mesh.x[i]), std::abs(b.mesh.y[i] - ref.mesh.y[i]),
                        std::abs(b.vx[i] - ref.vx[i]), std::abs(b.vy[i] - ref.vy[i])});
      scale = std::max({scale, std::abs(ref.vx[i]), std::abs(ref.vy[i])});
    }
  }
  pa.close(a.bodies(), a.connectivity(), params);
  CHECK(a.vx == b.vx);
  CHECK(a.vy == b.vy);
  INFO("largest difference from the written-out Verlet: " << worst << " (velocities up to " << scale << ")");
  CHECK(scale > 0.05);  // the lattice did move
  CHECK(worst < 1e-11);
  // close() with nothing pending changes nothing; after forget() a step is a fresh Physics's
  // from the same state.
  const std::vector<double> vx = a.vx;
  pa.close(a.bodies(), a.connectivity(), params);
  CHECK(a.vx == vx);
  pa.step(a.bodies(), a.connectivity(), params, 0.1);
  Organism2 f = a;
  pa.forget();
  CHECK_FALSE(pa.pending());
  Physics<2> fresh;
  pa.step(a.bodies(), a.connectivity(), params, 0.1);
  fresh.step(f.bodies(), f.connectivity(), params, 0.1);
  CHECK(a.mesh.x == f.mesh.x);
  CHECK(a.vy == f.vy);
}

TEST_CASE("Closing after every step gives the bits of never closing, over many batches of sub-steps", "[sim][physics]") {
  // Stiff enough for more sub-steps than one batch (kReestimateEvery): the pending kick is
  // carried across batch boundaries within a step and across steps.
  Organism2 a(test::lattice(6, 6, 2.0), 1.0);
  a.perturb(0.3, 43);
  Organism2 b = a;
  const Params params{.kd = 1000, .kv = 300, .damping = 0.3};
  Physics<2> pa, pb;
  int most = 0;
  for (int step = 0; step < 5; ++step) {
    const physics::StepReport r = pa.step(a.bodies(), a.connectivity(), params, 0.2);
    pb.step(b.bodies(), b.connectivity(), params, 0.2);
    pb.close(b.bodies(), b.connectivity(), params);
    most = std::max(most, r.substeps);
    INFO("step " << step << ": " << r.substeps << " sub-steps");
    CHECK(a.mesh.x == b.mesh.x);
    CHECK(a.mesh.y == b.mesh.y);
  }
  pa.close(a.bodies(), a.connectivity(), params);
  CHECK(a.vx == b.vx);
  CHECK(most > 32);
}

TEST_CASE("Preferred measures cached per simplex key give the bits of computing them afresh", "[sim][physics]") {
  // One Physics object is given keys (slots that stay with their tetrahedra) and lists whose
  // order shifts between steps, as a flip elsewhere shifts the step's compact list; a fresh
  // Physics without keys recomputes every preferred measure each time. A changed radius must
  // reach the cached measures of its tetrahedra, and a shifted list must not pick up another
  // tetrahedron's cached value.
  test::Mesh3 m = test::cube_grid(4, 3, 3, 2.0, 0.25, 9);
  const std::size_t n = m.x.size(), tets = m.tetrahedra.size();
  const auto edges = edges_of_tets(m.tetrahedra);
  std::vector<double> radius(n, 0.95);
  for (std::size_t i = 0; i < n; ++i) radius[i] += 0.01 * static_cast<double>(i % 7);
  std::vector<double> x = m.x, y = m.y, z = m.z, vx(n, 0), vy(n, 0), vz(n, 0), mass(n, 1);
  std::vector<std::int32_t> slot(tets);
  for (std::size_t t = 0; t < tets; ++t) slot[t] = static_cast<std::int32_t>(t);
  std::vector<std::array<std::int32_t, 4>> list = m.tetrahedra;
  Params params{.kd = 2, .kv = 3, .damping = 0.5};
  Physics<3> cached;
  for (int step = 0; step < 6; ++step) {
    INFO("step " << step);
    // Rotate the list and its keys together by a different amount each step.
    std::rotate(list.begin(), list.begin() + 5 + step, list.end());
    std::rotate(slot.begin(), slot.begin() + 5 + step, slot.end());
    if (step == 3) radius[10] *= 1.2;  // its tetrahedra's preferred volumes change
    std::vector<double> fx = x, fy = y, fz = z, fvx = vx, fvy = vy, fvz = vz;
    physics::Connectivity<3> keyed{edges, list};
    keyed.simplex_keys = slot;
    cached.step({{x, y, z}, {vx, vy, vz}, mass, radius, {}}, keyed, params, 0.1);
    cached.close({{x, y, z}, {vx, vy, vz}, mass, radius, {}}, keyed, params);  // fresh has no pending kick
    Physics<3> fresh;
    const physics::Bodies<3> fb{{fx, fy, fz}, {fvx, fvy, fvz}, mass, radius, {}};
    fresh.step(fb, physics::Connectivity<3>{edges, list}, params, 0.1);
    fresh.close(fb, physics::Connectivity<3>{edges, list}, params);
    CHECK(x == fx);
    CHECK(y == fy);
    CHECK(z == fz);
    CHECK(vz == fvz);
  }
}
