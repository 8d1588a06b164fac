// Physics<3> (Teschner et al. 2004 distance and volume terms, seed §4.3.1) on tetrahedral
// blocks: forces are the energy's gradient and conserve momentum, a compressed block recovers
// its volume, and under damping the energy never increases.
#include "physics/physics.h"
#include "tet_meshes.h"

#include <catch2/catch.hpp>

#include <cmath>

namespace {

using namespace sds;
using test::TetBody;

struct State {
  TetBody body;
  std::vector<double> vx, vy, vz, mass;
  physics::Bodies<3> bodies() {
    return {{body.x, body.y, body.z}, {vx, vy, vz}, mass, body.radius, {}};
  }
  physics::Connectivity<3> connectivity() const { return {body.edges, body.tets, {}, {}, {}, {}}; }
};

State make_state(TetBody body) {
  State s{std::move(body), {}, {}, {}, {}};
  const std::size_t n = s.body.size();
  s.vx.assign(n, 0), s.vy.assign(n, 0), s.vz.assign(n, 0);
  s.mass.assign(n, 1);
  return s;
}

physics::Params params() {
  physics::Params p;
  p.kd = 1, p.kv = 4, p.damping = 2;
  return p;
}

void relax(State& s, double time, double dt = 0.25) {
  physics::Physics<3> physics;
  for (double t = 0; t < time; t += dt) physics.step(s.bodies(), s.connectivity(), params(), dt);
  physics.close(s.bodies(), s.connectivity(), params());  // the velocities synchronous again
}

}  // namespace

TEST_CASE("Physics<3>: rest volume of a regular tetrahedron (Cayley-Menger)", "[surface][physics3d]") {
  CHECK(physics::rest_volume({1, 1, 1, 1, 1, 1}) == Approx(1 / (6 * std::sqrt(2.0))));
  CHECK(physics::rest_volume({1, 1, 1, std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0)}) == Approx(1.0 / 6));
  CHECK(physics::rest_volume({1, 1, 3, 1, 1, 1}) == 0);  // no such tetrahedron (a triangle inequality fails)
}

TEST_CASE("Physics<3>: elastic forces are minus the energy gradient and sum to zero", "[surface][physics3d]") {
  State s = make_state(test::box_body(2, 2, 2, 1.0, 0.2, 9));
  // Perturb every cell so no term is at rest.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  for (std::size_t v = 0; v < s.body.size(); ++v) s.body.x[v] += u(rng), s.body.y[v] += u(rng), s.body.z[v] += u(rng);
  const auto p = params();
  std::array<std::vector<double>, 3> force{std::vector<double>(s.body.size()), std::vector<double>(s.body.size()),
                                           std::vector<double>(s.body.size())};
  physics::Physics<3>::add_elastic_forces(s.bodies(), s.connectivity(), p, force);
  std::array<double, 3> sum{}, torque{};
  for (std::size_t v = 0; v < s.body.size(); ++v) {
    const double f[3] = {force[0][v], force[1][v], force[2][v]};
    const double x[3] = {s.body.x[v], s.body.y[v], s.body.z[v]};
    for (int k = 0; k < 3; ++k) sum[k] += f[k];
    torque[0] += x[1] * f[2] - x[2] * f[1], torque[1] += x[2] * f[0] - x[0] * f[2], torque[2] += x[0] * f[1] - x[1] * f[0];
  }
  for (int k = 0; k < 3; ++k) CHECK(sum[k] == Approx(0).margin(1e-10));
  for (int k = 0; k < 3; ++k) CHECK(torque[k] == Approx(0).margin(1e-10));  // rotation invariant energy
  // Central differences of the energy, for a few cells and every axis.
  const double h = 1e-6;
  for (std::size_t v : {0u, 5u, 13u, 26u}) {
    std::span<double> axes[3] = {s.body.x, s.body.y, s.body.z};
    for (int k = 0; k < 3; ++k) {
      const double x0 = axes[k][v];
      axes[k][v] = x0 + h;
      const double ep = physics::Physics<3>::energy(s.bodies(), s.connectivity(), p).elastic();
      axes[k][v] = x0 - h;
      const double em = physics::Physics<3>::energy(s.bodies(), s.connectivity(), p).elastic();
      axes[k][v] = x0;
      INFO("cell " << v << " axis " << k);
      CHECK(force[k][v] == Approx(-(ep - em) / (2 * h)).margin(1e-6));
    }
  }
}

TEST_CASE("Physics<3>: a compressed block recovers its volume", "[surface][physics3d]") {
  State s = make_state(test::box_body(4, 4, 4, 1.0));
  relax(s, 40);  // the block's own equilibrium (edges of a cube split cannot all be at rest length)
  const double rest = test::total_volume(s.body);
  double cx = 0, cy = 0, cz = 0;
  for (std::size_t v = 0; v < s.body.size(); ++v) cx += s.body.x[v], cy += s.body.y[v], cz += s.body.z[v];
  cx /= s.body.size(), cy /= s.body.size(), cz /= s.body.size();
  for (std::size_t v = 0; v < s.body.size(); ++v) {  // squash to 60% height and 90% width
    s.body.x[v] = cx + 0.9 * (s.body.x[v] - cx);
    s.body.y[v] = cy + 0.9 * (s.body.y[v] - cy);
    s.body.z[v] = cz + 0.6 * (s.body.z[v] - cz);
  }
  const double squashed = test::total_volume(s.body);
  REQUIRE(squashed < 0.6 * rest);
  relax(s, 40);
  const double recovered = test::total_volume(s.body);
  INFO("rest " << rest << ", squashed " << squashed << ", recovered " << recovered);
  CHECK(recovered == Approx(rest).epsilon(0.01));
  for (const auto& t : s.body.tets) CHECK(test::signed_volume(s.body, t) > 0);
  // At rest again: little kinetic energy left.
  CHECK(physics::Physics<3>::energy(s.bodies(), s.connectivity(), params()).kinetic < 1e-6);
}

TEST_CASE("Physics<3>: under damping the energy never increases", "[surface][physics3d]") {
  State s = make_state(test::box_body(3, 3, 3, 1.0, 0.3, 4));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (std::size_t v = 0; v < s.body.size(); ++v) s.vx[v] = u(rng), s.vy[v] = u(rng), s.vz[v] = u(rng);
  physics::Physics<3> physics;
  auto p = params();
  p.damping = 0.5;
  double previous = physics::Physics<3>::energy(s.bodies(), s.connectivity(), p).total();
  const double initial = previous;
  for (int step = 0; step < 200; ++step) {
    physics.step(s.bodies(), s.connectivity(), p, 0.05);
    physics.close(s.bodies(), s.connectivity(), p);  // velocities synchronous (the same path on)
    const double e = physics::Physics<3>::energy(s.bodies(), s.connectivity(), p).total();
    INFO("step " << step << ": " << previous << " -> " << e);
    REQUIRE(e <= previous * (1 + 1e-9) + 1e-12);
    previous = e;
  }
  CHECK(previous < 0.1 * initial);
}
