// Diffusion and decay (spec §5 step 2): conservation, bounds for any D, decay length of a
// held source, uniform fields, in 2D and 3D.
#include <catch2/catch.hpp>

#include "diffusion/diffusion.h"
#include "meshes.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>

using namespace sds;
using diffusion::Diffuser;
using diffusion::Operator;
using diffusion::Protein;

namespace {

std::vector<double> random_field(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> p(n);
  for (double& v : p) v = u(rng);
  return p;
}

Operator operator_of(const test::Mesh2& m) { return diffusion::build_operator_2d(m.x, m.y, m.triangles); }
Operator operator_of(const test::Mesh3& m) { return diffusion::build_operator_3d(m.x, m.y, m.z, m.tetrahedra); }

// Slope of the least-squares line through (x, log p) over the cells with x in [lo, hi].
double decay_length(const std::vector<double>& x, const std::vector<double>& p, double lo, double hi) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] < lo || x[i] > hi) continue;
    const double ly = std::log(p[i]);
    n += 1;
    sx += x[i];
    sy += ly;
    sxx += x[i] * x[i];
    sxy += x[i] * ly;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  return -1 / slope;
}

}  // namespace

TEST_CASE("2D operator: dual areas sum to the mesh area, weights symmetric and non-negative", "[sim][diffusion]") {
  for (double jitter : {0.0, 0.3}) {
    const test::Mesh2 m = test::grid(12, 9, 0.5, jitter, 7);
    const Operator op = operator_of(m);
    CHECK(op.total_volume() == Approx(11 * 0.5 * 8 * 0.5).epsilon(1e-12));
    for (int i = 0; i < op.cells; ++i) {
      CHECK(op.volume[i] > 0);
      for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e) {
        CHECK(op.weight[e] >= 0);
        const int j = op.neighbour[e];
        if (e > op.row_start[i]) CHECK(op.neighbour[e - 1] < j);
        bool found = false;
        for (int f = op.row_start[j]; f < op.row_start[j + 1]; ++f)
          if (op.neighbour[f] == i) found = op.weight[f] == op.weight[e];
        CHECK(found);
      }
    }
    if (jitter == 0) CHECK(op.clamped_edges == 0);
  }
}

TEST_CASE("2D operator reproduces the Laplacian of a quadratic on a regular grid", "[sim][diffusion]") {
  // L(x² + y²) = 4 at interior cells (the cotangent Laplacian is exact on quadratics there).
  const test::Mesh2 m = test::grid(9, 9, 0.25);
  const Operator op = operator_of(m);
  for (int i = 0; i < op.cells; ++i) {
    const int gi = i % m.nx, gj = i / m.nx;
    if (gi == 0 || gj == 0 || gi == m.nx - 1 || gj == m.ny - 1) continue;
    double lap = 0;
    const double fi = m.x[i] * m.x[i] + m.y[i] * m.y[i];
    for (int e = op.row_start[i]; e < op.row_start[i + 1]; ++e) {
      const int j = op.neighbour[e];
      lap += op.weight[e] * (m.x[j] * m.x[j] + m.y[j] * m.y[j] - fi);
    }
    CHECK(lap / op.volume[i] == Approx(4).epsilon(1e-12));
  }
}

TEST_CASE("Diffusion conserves the amount to 1e-12 relative", "[sim][diffusion]") {
  const test::Mesh2 m = test::grid(24, 16, 0.5, 0.35, 3);
  const Operator op = operator_of(m);
  Diffuser diffuser;
  diffuser.set_operator(op);
  double worst = 0;
  for (double d : {0.0, 1e-3, 1.0, 1e3, 1e6}) {
    for (double dt : {1e-3, 0.1, 10.0, 1e4}) {
      std::vector<double> p = random_field(op.cells, 11);
      const double before = op.amount(p);
      for (int step = 0; step < 20; ++step) diffuser.step(p, {}, Protein{d, 0}, dt);
      const double error = std::abs(op.amount(p) - before) / before;
      worst = std::max(worst, error);
      INFO("D = " << d << " dt = " << dt);
      CHECK(error < 1e-12);
    }
  }
  std::printf("[diffusion] worst relative amount error over D, dt: %.3g (clamped edges: %d)\n", worst,
              op.clamped_edges);
}

TEST_CASE("Concentrations stay in [0,1] for any D and dt", "[sim][diffusion]") {
  const test::Mesh2 m = test::grid(20, 20, 0.3, 0.4, 5);
  const Operator op = operator_of(m);
  Diffuser diffuser;
  diffuser.set_operator(op);
  std::vector<double> source(op.cells);
  for (int i = 0; i < op.cells; ++i) source[i] = i % 7 == 0 ? 50.0 : i % 5 == 0 ? -30.0 : 0.0;
  for (double d : {0.0, 1e-3, 1.0, 1e3, 1e6}) {
    for (double dt : {1e-3, 1.0, 1e3}) {
      for (double c : {0.0, 2.0}) {
        std::vector<double> p(op.cells);
        for (int i = 0; i < op.cells; ++i) p[i] = (i / 3) % 2;  // sharp 0/1 stripes
        for (int step = 0; step < 10; ++step) {
          diffuser.step(p, step % 2 ? std::span<const double>(source) : std::span<const double>(), Protein{d, c}, dt);
          for (double v : p) {
            INFO("D = " << d << " dt = " << dt << " C = " << c);
            REQUIRE(v >= 0);
            REQUIRE(v <= 1);
          }
        }
      }
    }
  }
}

TEST_CASE("Pure diffusion needs no clamping: an M-matrix keeps values inside the initial range", "[sim][diffusion]") {
  const test::Mesh2 m = test::grid(20, 20, 0.3, 0.4, 9);
  const Operator op = operator_of(m);
  Diffuser diffuser;
  diffuser.set_operator(op);
  std::vector<double> p(op.cells);
  for (int i = 0; i < op.cells; ++i) p[i] = 0.2 + 0.6 * ((i / 4) % 2);
  for (int step = 0; step < 10; ++step) {
    diffuser.step(p, {}, Protein{5.0, 0}, 0.7);
    for (double v : p) {
      REQUIRE(v >= 0.2 - 1e-12);
      REQUIRE(v <= 0.8 + 1e-12);
    }
  }
}

TEST_CASE("A uniform field stays uniform (and decays uniformly)", "[sim][diffusion]") {
  const test::Mesh2 m = test::grid(15, 11, 1.0, 0.4, 2);
  const Operator op = operator_of(m);
  Diffuser diffuser;
  diffuser.set_operator(op);
  for (double c : {0.0, 0.5}) {
    std::vector<double> p(op.cells, 0.37);
    double expected = 0.37;
    for (int step = 0; step < 10; ++step) {
      diffuser.step(p, {}, Protein{3.0, c}, 0.2);
      expected /= 1 + 0.2 * c;
    }
    for (double v : p) CHECK(v == Approx(expected).margin(1e-13));
  }
}

TEST_CASE("A source held at 1 with decay gives exp(-d/lambda), lambda = sqrt(D/C) within 5%", "[sim][diffusion]") {
  const double d = 4.0, c = 0.25, lambda = std::sqrt(d / c);  // λ = 4 cell spacings
  struct Case {
    double jitter;
    bool delaunay;
  };
  for (Case mesh_case : {Case{0.0, false}, Case{0.25, true}, Case{0.25, false}}) {
    const double jitter = mesh_case.jitter;
    const test::Mesh2 m = test::grid(161, 6, 1.0, jitter, 13, mesh_case.delaunay);
    const Operator op = operator_of(m);
    Diffuser diffuser;
    diffuser.set_operator(op);
    std::vector<double> p(op.cells, 0.0);
    for (int step = 0; step < 400; ++step) {
      for (int i = 0; i < op.cells; ++i)
        if (i % m.nx == 0) p[i] = 1;  // the source column
      diffuser.step(p, {}, Protein{d, c}, 0.5);
    }
    for (int i = 0; i < op.cells; ++i)
      if (i % m.nx == 0) p[i] = 1;
    const double fitted = decay_length(m.x, p, 40, 120);  // the middle of the strip
    std::printf("[diffusion] strip jitter %.2f%s: fitted lambda %.5f vs sqrt(D/C) %.5f (%.3f%%), clamped edges %d\n",
                jitter, mesh_case.delaunay ? " (Delaunay diagonals)" : " (fixed diagonals)", fitted, lambda, 100 * (fitted - lambda) / lambda, op.clamped_edges);
    CHECK(std::abs(fitted - lambda) / lambda < 0.05);
  }
}

TEST_CASE("3D operator: dual volumes sum to the volume; conservation, bounds and uniform fields", "[sim][diffusion]") {
  const test::Mesh3 m = test::cube_grid(6, 5, 4, 0.5, 0.25, 4);
  const Operator op = operator_of(m);
  CHECK(op.total_volume() == Approx(5 * 4 * 3 * 0.125).epsilon(1e-12));
  Diffuser diffuser;
  diffuser.set_operator(op);
  for (double d : {0.0, 1.0, 1e6}) {
    std::vector<double> p = random_field(op.cells, 21);
    const double before = op.amount(p);
    for (int step = 0; step < 10; ++step) diffuser.step(p, {}, Protein{d, 0}, 1.0);
    CHECK(std::abs(op.amount(p) - before) / before < 1e-12);
    for (double v : p) CHECK((v >= 0 && v <= 1));
  }
  std::vector<double> p(op.cells, 0.6);
  diffuser.step(p, {}, Protein{2.0, 0}, 1.0);
  for (double v : p) CHECK(v == Approx(0.6).margin(1e-13));
}

TEST_CASE("3D: a held source on a bar decays with lambda = sqrt(D/C) within 5%", "[sim][diffusion]") {
  const double d = 4.0, c = 0.25, lambda = std::sqrt(d / c);
  const test::Mesh3 m = test::cube_grid(81, 3, 3, 1.0);
  const Operator op = operator_of(m);
  Diffuser diffuser;
  diffuser.set_operator(op);
  std::vector<double> p(op.cells, 0.0);
  for (int step = 0; step < 300; ++step) {
    for (int i = 0; i < op.cells; ++i)
      if (m.x[i] == 0) p[i] = 1;
    diffuser.step(p, {}, Protein{d, c}, 0.5);
  }
  const double fitted = decay_length(m.x, p, 20, 60);
  std::printf("[diffusion] 3D bar: fitted lambda %.5f vs %.5f (%.3f%%)\n", fitted, lambda,
              100 * (fitted - lambda) / lambda);
  CHECK(std::abs(fitted - lambda) / lambda < 0.05);
}

TEST_CASE("Solver effort on a 200 x 200 grid (printed, not timed)", "[sim][diffusion]") {
  const test::Mesh2 m = test::grid(200, 200, 1.0, 0.2, 6, true);
  const Operator op = operator_of(m);
  Diffuser diffuser;
  diffuser.set_operator(op);
  for (double d : {1e-3, 1.0, 1e3, 1e6}) {
    std::vector<double> p = random_field(op.cells, 2);
    const double before = op.amount(p);
    diffusion::StepReport report;
    for (int step = 0; step < 3; ++step) report = diffuser.step(p, {}, Protein{d, 0}, 1.0);
    const double error = std::abs(op.amount(p) - before) / before;
    std::printf("[diffusion] 40000 cells, D %.0e dt 1: %d CG iterations, residual %.2g, amount error %.2g, fix %.2g\n",
                d, report.iterations, report.residual, error, report.mass_fix);
    CHECK(error < 1e-12);
  }
}

TEST_CASE("A joint solve of several proteins gives each one's own solve, to the bit", "[sim][diffusion]") {
  // Proteins of different D and C on one operator, with sources, first iterates and one that
  // decays without diffusing, solved together (including more than one group of jobs) and
  // one at a time: the values, iteration counts, residuals and clamps must be identical. On a
  // small mesh (one row chunk) and on one of several chunks (the per-chunk partial sums of
  // different proteins side by side).
  const int rows = GENERATE(20, 80);
  const test::Mesh2 m = test::grid(30 * rows / 20, rows, 0.5, 0.35, 7);
  REQUIRE((rows == 20) == (chunk_count(std::size_t(m.x.size())) == 1));
  const Operator op = operator_of(m);
  const int n = op.cells;
  const Protein kinds[] = {{1.0, 0.05}, {0.05, 0.2}, {0.0, 0.2}, {30.0, 0.0}, {1e-3, 1.0}};
  constexpr int kSystems = 11;  // more than a joint pass's group of 4
  std::vector<std::vector<double>> alone(kSystems), joint(kSystems), source(kSystems), guess(kSystems);
  for (int s = 0; s < kSystems; ++s) {
    alone[s] = joint[s] = random_field(n, 100 + s);
    source[s] = random_field(n, 200 + s);
    for (double& v : source[s]) v -= 0.5;  // production and consumption
    if (s % 3 != 1) {
      guess[s] = random_field(n, 300 + s);
      for (int i = 0; i < n; ++i) guess[s][i] = 0.9 * alone[s][i] + 0.1 * guess[s][i];
    }
  }
  Diffuser one, all;
  std::vector<Diffuser::System> systems;
  for (int s = 0; s < kSystems; ++s) systems.push_back({joint[s], source[s], kinds[s % 5], guess[s]});
  std::vector<diffusion::StepReport> reports(kSystems);
  for (int step = 0; step < 3; ++step) {
    all.step(op, systems, 0.3, reports);
    for (int s = 0; s < kSystems; ++s) {
      const diffusion::StepReport r = one.step(op, alone[s], source[s], kinds[s % 5], 0.3, guess[s]);
      INFO("step " << step << ", system " << s);
      CHECK(joint[s] == alone[s]);
      CHECK(reports[s].iterations == r.iterations);
      CHECK(reports[s].residual == r.residual);
      CHECK(reports[s].clamped_cells == r.clamped_cells);
      CHECK(reports[s].mass_fix == r.mass_fix);
      if (kinds[s % 5].diffusion > 0) {
        CHECK(r.iterations > 0);
        // The shared operator reads are counted once: the joint solve moves fewer bytes.
        CHECK(reports[s].bytes < r.bytes);
      }
    }
  }
}

extern std::atomic<long> g_allocations;  // tests/collision/alloc_count.cpp

TEST_CASE("The solve reports NaN values (which the clamp keeps) in its store pass", "[sim][diffusion]") {
  const test::Mesh2 m = test::grid(90, 60, 0.5, 0.35, 3);  // several row chunks
  const Operator op = operator_of(m);
  for (const Protein kind : {Protein{0.5, 0.1}, Protein{0.0, 0.1}}) {
    INFO("diffusion " << kind.diffusion);
    std::vector<double> p = random_field(op.cells, 5), source(static_cast<std::size_t>(op.cells), 0.0);
    Diffuser d;
    CHECK(d.step(op, p, source, kind, 0.1).non_finite_cells == 0);
    source[100] = std::nan("");
    const diffusion::StepReport r = d.step(op, p, source, kind, 0.1);
    CHECK(r.non_finite_cells > 0);
    CHECK(std::isnan(p[100]));
  }
}

TEST_CASE("A warm Diffuser's joint solve does not allocate", "[sim][diffusion]") {
  const test::Mesh2 m = test::grid(20, 12, 0.5, 0.35, 9);
  const Operator op = operator_of(m);
  std::vector<double> a = random_field(op.cells, 1), b = random_field(op.cells, 2), c = random_field(op.cells, 3);
  const std::vector<Diffuser::System> systems = {
      {a, {}, {1.0, 0.1}, {}}, {b, {}, {0.05, 0.2}, {}}, {c, {}, {0.0, 0.2}, {}}};
  std::vector<diffusion::StepReport> reports(systems.size());
  Diffuser diffuser;
  diffuser.step(op, systems, 0.1, reports);  // warms its vectors
  const long before = g_allocations.load();
  diffuser.step(op, systems, 0.1, reports);
  CHECK(g_allocations.load() - before == 0);
  CHECK(reports[0].iterations > 0);
}
