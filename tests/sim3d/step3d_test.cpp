// The 3D step (issue 5): the compact tetrahedral connectivity agrees with the complex, and a
// whole step with a hand-written ABI kernel (diffusion, growth, divisions with and without a
// direction, deaths, active forces) keeps the complex valid, gives the same bits for any
// thread count and with the connectivity rebuilt every step, and a compressed organism pushed
// into itself is repaired rather than inverted.
#include <catch2/catch.hpp>

#include "sim/adjacency3d.h"
#include "sim/simulation.h"
#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <algorithm>
#include <cmath>
#include <random>

using namespace sds;

TEST_CASE("Adjacency3 agrees with the complex: neighbours, boundary flags, edges, incidence", "[sim3d]") {
  Complex k = mesh3d::sphere(3.0, 400);
  // Some divisions and deaths so that slots are reused and the order is not TetGen's.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  std::vector<CellIndex> cells = k.cells();
  for (int i = 0; i < 60; ++i) topo3d::divide(k, cells[static_cast<size_t>(i) * 5], Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
  for (int i = 0; i < 10; ++i) topo3d::kill(k, cells[static_cast<size_t>(i) * 7 + 1]);
  REQUIRE(k.validate().empty());
  Adjacency a;
  Adjacency3 a3;
  a3.build(k, a);
  REQUIRE(a.cells() == k.cell_count());
  REQUIRE(a3.tets.size() == k.simplex_count());
  size_t boundary = 0;
  for (size_t i = 0; i < a.cells(); ++i) {
    const CellIndex c = a.live[i];
    REQUIRE(a.compact_of[c] == static_cast<int32_t>(i));
    std::vector<CellIndex> expected = k.neighbours(c), got;
    for (int32_t e = a.row_start[i]; e < a.row_start[i + 1]; ++e) got.push_back(a.live[static_cast<size_t>(a.neighbour[static_cast<size_t>(e)])]);
    REQUIRE(got == expected);
    CHECK(static_cast<bool>(a.on_boundary[i]) == topo3d::on_boundary(k, c));
    boundary += a.on_boundary[i];
    // Edges of the cell, in the layout of row_start.
    for (int32_t e = a.row_start[i]; e < a.row_start[i + 1]; ++e) {
      const int32_t code = a.cell_edges[static_cast<size_t>(e)];
      const auto& edge = a.edges[static_cast<size_t>(code / 2)];
      REQUIRE(edge[static_cast<size_t>(code % 2)] == static_cast<int32_t>(i));
      REQUIRE(edge[static_cast<size_t>(1 - code % 2)] == a.neighbour[static_cast<size_t>(e)]);
    }
    // Tetrahedra of the cell: increasing, each holding the cell at the given corner.
    int32_t last = -1;
    for (int32_t e = a3.tet_start[i]; e < a3.tet_start[i + 1]; ++e) {
      const int32_t code = a3.cell_tets[static_cast<size_t>(e)];
      REQUIRE(code > last);
      last = code;
      REQUIRE(a3.tets[static_cast<size_t>(code / 4)][static_cast<size_t>(code % 4)] == static_cast<int32_t>(i));
    }
    REQUIRE(static_cast<size_t>(a3.tet_start[i + 1] - a3.tet_start[i]) == k.incident(c).size());
  }
  CHECK(boundary > 0);
  CHECK(boundary < a.cells());
  REQUIRE(std::is_sorted(a.edges.begin(), a.edges.end()));
  REQUIRE(std::adjacent_find(a.edges.begin(), a.edges.end()) == a.edges.end());
  REQUIRE(a.edges.size() * 2 == a.neighbour.size());
}

namespace {

// A hand-written 3D kernel: protein 0 produced at -x and read by neighbours; growth where it is,
// divisions when large (along x for half of them, least resistance for the rest), rare deaths,
// boundary cells pushed outwards, a state set to the cell's volume.
void kernel3d(const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t begin, int64_t end) {
  for (int64_t i = begin; i < end; ++i) {
    double around = 0;
    for (int32_t e = c->nbr_begin[i]; e < c->nbr_begin[i + 1]; ++e) around += c->protein[0][c->nbr_index[e]];
    const int32_t valence = c->nbr_begin[i + 1] - c->nbr_begin[i];
    const double mean = valence ? around / valence : 0.0;
    const uint64_t h = sds_mix64(c->id[i] ^ (g->step * 0x9e3779b97f4a7c15ULL) ^ g->seed);
    const double rnd = static_cast<double>(h >> 11) * 0x1.0p-53;
    o->gene_activity[0][i] = mean;
    o->protein_rate[0][i] = c->x[i] < -1.5 ? 1.0 : -0.1 * c->protein[0][i];
    o->growth[i] = 0.3 * mean;
    o->move_x[i] = c->on_boundary[i] ? 0.05 * c->x[i] : 0.0;
    o->move_y[i] = c->on_boundary[i] ? 0.05 * c->y[i] : 0.0;
    o->move_z[i] = c->on_boundary[i] ? 0.05 * c->z[i] : 0.0;
    o->divide[i] = c->radius[i] > 0.5;
    o->divide_x[i] = rnd < 0.5 ? 1.0 : 0.0;
    o->divide_y[i] = 0;
    o->divide_z[i] = 0;
    o->die[i] = rnd > 0.998;
    o->become[i] = -1;
    o->state_value[0][i] = c->volume[i];
    o->state_set[0][i] = 1;
    o->protein_value[0][i] = 0;
    o->protein_set[0][i] = 0;
  }
}

GenomeSpec genome3d() {
  GenomeSpec g;
  g.dimensions = 3;
  g.dt = 0.02;
  g.seed = 11;
  g.proteins = {{"A", 0.2, 0.02}};
  g.states = {"vol"};
  g.genes = {"g"};
  g.kernel = kernel3d;
  return g;
}

Organism organism3d(double radius = 3.0, int cells = 300) {
  Organism o(mesh3d::sphere(radius, cells));
  o.resize(1, 1, 1);
  for (CellIndex c : o.complex.cells()) {
    o.protein[0][c] = o.complex.position_data(c)[0] < -1.5 ? 1.0 : 0.0;
    o.mass[c] = cell_mass(3, o.complex.radius(c));
  }
  return o;
}

struct Outcome {
  uint64_t hash;
  size_t cells0, cells;
};

Outcome run(int threads, int steps, bool rebuild_every_step, double radius = 3.0, int cells = 300) {
  Simulation sim(genome3d(), organism3d(radius, cells), threads);
  const size_t cells0 = static_cast<const Simulation&>(sim).organism().complex.cell_count();
  for (int s = 0; s < steps; ++s) {
    if (rebuild_every_step) (void)sim.organism();
    const bool ok = sim.step();
    INFO("step " << s << ": " << sim.error().stage << ": " << sim.error().message);
    REQUIRE(ok);
    const Complex& k = static_cast<const Simulation&>(sim).organism().complex;
    for (SimplexIndex t : k.simplices()) REQUIRE(k.signed_volume(t) > 0);
  }
  const Complex& k = static_cast<const Simulation&>(sim).organism().complex;
  const std::vector<std::string> problems = k.validate();
  const std::string first_problem = problems.empty() ? std::string() : problems[0];
  INFO(first_problem);
  REQUIRE(problems.empty());
  return {sim.state_hash(), cells0, k.cell_count()};
}

}  // namespace

TEST_CASE("The 3D step keeps the complex valid and is bit-identical for any thread count", "[sim3d]") {
  const int steps = 30;
  const Outcome one = run(1, steps, false);
  CHECK(one.cells > one.cells0 + 20);  // it divided (the determinism check has teeth)
  CHECK(run(2, steps, false).hash == one.hash);
  CHECK(run(1, steps, true).hash == one.hash);
}

TEST_CASE("The 3D step is bit-identical for any thread count when its work is split into chunks", "[sim3d]") {
  // Over 4096 cells (and four times as many tetrahedra) every parallel pass of the step has
  // several chunks for the threads to share: connectivity rebuild, kernel, operator, solve,
  // physics, collisions, the mesh stage's scans.
  const int steps = 12;
  const Outcome one = run(1, steps, false, 7.5, 5000);
  REQUIRE(chunk_count(one.cells0) > 1);
  CHECK(one.cells > one.cells0);  // it divided
  CHECK(run(2, steps, false, 7.5, 5000).hash == one.hash);
}

TEST_CASE("3D diffusion spreads the protein and keeps its amount without sources and decay", "[sim3d]") {
  GenomeSpec g;
  g.dimensions = 3;
  g.dt = 0.05;
  g.proteins = {{"A", 0.5, 0.0}};
  g.genes = {"g"};
  g.spring = g.volume = 0;  // no forces: the cells stay put and the dual volumes with them
  g.collisions = false;
  g.kernel = [](const SdsCells*, const SdsGlobals*, const SdsOutputs* o, int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      o->gene_activity[0][i] = 0;
      o->protein_rate[0][i] = 0;
      o->growth[i] = 0;
      o->move_x[i] = o->move_y[i] = o->move_z[i] = 0;
      o->divide[i] = o->die[i] = 0;
      o->become[i] = -1;
      o->protein_set[0][i] = 0;
    }
  };
  Organism o(mesh3d::sphere(3.0, 300));
  o.resize(1, 0, 1);
  for (CellIndex c : o.complex.cells()) {
    o.protein[0][c] = o.complex.position_data(c)[0] < 0 ? 1.0 : 0.0;
    o.mass[c] = cell_mass(3, o.complex.radius(c));
  }
  Simulation sim(g, std::move(o), 1);
  const double before = sim.protein_amount(0);
  for (int s = 0; s < 20; ++s) REQUIRE(sim.step());
  const Complex& k = static_cast<const Simulation&>(sim).organism().complex;
  // Implicit diffusion conserves Σ V P (V the P1 dual volumes) to the solver's tolerance within
  // a step; the mesh stage's quality flips move dual volume between cells between steps (the
  // cells stay put), which changes Σ V P by ~0.1% over these 20 steps.
  const double after = sim.protein_amount(0);
  CHECK(after == Approx(before).epsilon(5e-3));
  // The step mixed the two halves: no cell keeps exactly 0 or 1.
  double lo = 1, hi = 0;
  for (CellIndex c : k.cells()) {
    lo = std::min(lo, static_cast<const Simulation&>(sim).organism().protein[0][c]);
    hi = std::max(hi, static_cast<const Simulation&>(sim).organism().protein[0][c]);
  }
  CHECK(lo > 0.0);
  CHECK(hi < 1.0);
}

TEST_CASE("3D: two proteins solved together on several row chunks each keep their amount", "[sim3d]") {
  // Over 4096 cells the joint solve's per-chunk sums of the proteins lie side by side (a
  // protein's amount correction once came partly from the clamp counts of the one before it).
  GenomeSpec g;
  g.dimensions = 3;
  g.dt = 0.05;
  g.proteins = {{"A", 0.5, 0.0}, {"B", 0.2, 0.0}};
  g.genes = {"g"};
  g.spring = g.volume = 0;
  g.collisions = false;
  g.kernel = [](const SdsCells*, const SdsGlobals*, const SdsOutputs* o, int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      o->gene_activity[0][i] = 0;
      o->protein_rate[0][i] = o->protein_rate[1][i] = 0;
      o->growth[i] = 0;
      o->move_x[i] = o->move_y[i] = o->move_z[i] = 0;
      o->divide[i] = o->die[i] = 0;
      o->become[i] = -1;
      o->protein_set[0][i] = o->protein_set[1][i] = 0;
    }
  };
  Organism o(mesh3d::sphere(7.5, 5000));
  o.resize(2, 0, 1);
  for (CellIndex c : o.complex.cells()) {
    const double x = o.complex.position_data(c)[0];
    o.protein[0][c] = x < 0 ? 1.0 : 0.0;
    o.protein[1][c] = x > 2 ? 0.8 : 0.0;
    o.mass[c] = cell_mass(3, o.complex.radius(c));
  }
  Simulation sim(g, std::move(o), 2);
  const Simulation& view = sim;
  REQUIRE(chunk_count(view.organism().complex.cell_count()) > 1);
  const double a = sim.protein_amount(0), b = sim.protein_amount(1);
  for (int s = 0; s < 5; ++s) REQUIRE(sim.step());
  // (to the quality flips' share, as in the test above)
  CHECK(sim.protein_amount(0) == Approx(a).epsilon(5e-3));
  CHECK(sim.protein_amount(1) == Approx(b).epsilon(5e-3));
  double most = 0;
  for (CellIndex c : view.organism().complex.cells()) most = std::max(most, view.organism().protein[1][c]);
  CHECK(most <= 0.8);
}

TEST_CASE("3D: cells that physics moves where flips cannot keep the mesh valid are put back and counted",
          "[sim3d][mesh]") {
  // One interior cell is driven far through its neighbours in one step: the tetrahedra of its
  // star turn over, no flip repairs that, and the mesh stage puts the corners back.
  auto run = [](double speed, Eigen::Vector3d& start, Eigen::Vector3d& end) {
    Organism o(mesh3d::sphere(3.0, 300));
    o.resize(0, 0, 1);
    CellIndex centre = kNone;
    for (CellIndex c : o.complex.cells()) {
      o.mass[c] = cell_mass(3, o.complex.radius(c));
      if (centre == kNone || Eigen::Vector3d(o.complex.position_data(c)).norm() <
                                 Eigen::Vector3d(o.complex.position_data(centre)).norm())
        centre = c;
    }
    const CellId target = o.complex.id(centre);
    start = Eigen::Vector3d(o.complex.position_data(centre));
    GenomeSpec g;
    g.dimensions = 3;
    g.dt = 0.02;
    g.genes = {"g"};
    g.kernel = [target, speed](const SdsCells* c, const SdsGlobals*, const SdsOutputs* out, int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        out->gene_activity[0][i] = 0;
        out->growth[i] = 0;
        out->move_x[i] = c->id[i] == target ? speed : 0.0;
        out->move_y[i] = out->move_z[i] = 0;
        out->divide[i] = out->die[i] = 0;
        out->become[i] = -1;
      }
    };
    Simulation sim(g, std::move(o), 1);
    REQUIRE(sim.step());
    REQUIRE(sim.organism().complex.validate().empty());
    const Complex& k = sim.organism().complex;
    for (CellIndex c : k.cells())
      if (k.id(c) == target) end = Eigen::Vector3d(k.position_data(c));
    return sim.position_restores();
  };
  Eigen::Vector3d start, end;
  const Simulation::PositionRestores pushed = run(1e5, start, end);
  CHECK(pushed.steps == 1);
  CHECK(pushed.cells >= 1);
  CHECK(pushed.first_step == 0);
  CHECK(end == start);  // put back exactly where the step began
  const Simulation::PositionRestores calm = run(0.0, start, end);
  CHECK(calm.steps == 0);
  CHECK(calm.cells == 0);
  CHECK(calm.first_step == -1);
}

namespace {

// A sphere's distal zone (x > zone, near the x axis) grows and divides along x, five
// generations, no signalling: the daughters crowd it.
GenomeSpec crowded_zone_genome(double zone) {
  GenomeSpec g;
  g.dimensions = 3;
  g.dt = 0.02;
  g.spring = 12;
  g.volume = 6;
  g.damping = 0.6;
  g.genes = {"grow", "divide"};
  g.kernel = [zone](const SdsCells* c, const SdsGlobals*, const SdsOutputs* o, int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const bool in = c->x[i] > zone && c->y[i] * c->y[i] + c->z[i] * c->z[i] < 1.5 && c->generation[i] < 5;
      const bool grow = in && c->radius[i] < 0.5, divide = in && c->radius[i] > 0.45 && c->age[i] > 0.5;
      o->gene_activity[0][i] = grow;
      o->gene_activity[1][i] = divide;
      o->growth[i] = grow ? 0.1 : 0.0;
      o->move_x[i] = o->move_y[i] = o->move_z[i] = 0;
      o->divide[i] = divide;
      o->divide_x[i] = 1;
      o->divide_y[i] = o->divide_z[i] = 0;
      o->die[i] = 0;
      o->become[i] = -1;
    }
  };
  return g;
}

Organism sphere_organism(double radius, int cells) {
  Organism o(mesh3d::sphere(radius, cells));
  o.resize(0, 0, 2);
  for (CellIndex c : o.complex.cells()) o.mass[c] = cell_mass(3, o.complex.radius(c));
  return o;
}

}  // namespace

TEST_CASE("3D: a crowded growth zone keeps its mesh and pushes the tip out", "[sim3d][mesh]") {
  // The distal zone of a sphere grows and divides along x (no signalling): the daughters crowd
  // it, physics presses slivers flat and over, and the mesh stage has to keep up. When the
  // corners of such slivers were only put back, they were put back every step and never moved
  // again: 22878 positions in 265 of 300 steps, an edge crushed to 0.006 of its rest length, 143
  // tetrahedra under 5 degrees, a cell of 46 neighbours, the tip at x = 4.2. With edge removal,
  // surface repairs and smoothing: 205 positions in 26 steps, 0.42, none, 22 and 4.9.
  Simulation sim(crowded_zone_genome(1.5), sphere_organism(2.5, 300), 1);
  for (int s = 0; s < 300; ++s) REQUIRE(sim.step());
  const Complex& k = sim.organism().complex;
  REQUIRE(k.validate().empty());
  const Simulation::PositionRestores r = sim.position_restores();
  INFO("positions put back " << r.cells << " in " << r.steps << " steps");
  CHECK(r.steps < 100);
  CHECK(r.cells < 1500);
  double tip = -1e9, worst_ratio = 1e9;
  for (CellIndex c : k.cells()) {
    tip = std::max(tip, k.position_data(c)[0]);
    for (CellIndex n : k.neighbours(c)) {
      const double l = (Eigen::Vector3d(k.position_data(c)) - Eigen::Vector3d(k.position_data(n))).norm();
      worst_ratio = std::min(worst_ratio, l / (k.radius(c) + k.radius(n)));
    }
  }
  const topo3d::QualityStats q = topo3d::measure_quality(k, 5.0);
  INFO("cells " << k.cell_count() << ", tip at x = " << tip << ", shortest edge over rest " << worst_ratio
                << ", tetrahedra under 5 degrees " << q.below_threshold << ", valence " << q.max_valence);
  CHECK(k.cell_count() > 400);
  CHECK(tip > 4.6);
  CHECK(worst_ratio > 0.15);
  CHECK(q.below_threshold <= 3);
  CHECK(q.max_valence <= 30);
}

TEST_CASE("3D: the mesh stage's repairs and smoothing give the same bits for any thread count",
          "[sim3d][mesh]") {
  // A larger crowded zone (several chunks of tetrahedra, so the scans run on both threads) in
  // which the repairs, the surface removals and the smoothing all act.
  auto run = [](int threads) {
    Simulation sim(crowded_zone_genome(2.5), sphere_organism(4.0, 1500), threads);
    for (int s = 0; s < 150; ++s) REQUIRE(sim.step());
    return std::make_pair(sim.organism().complex, sim.position_restores());
  };
  const auto [one, restores1] = run(1);
  const auto [two, restores2] = run(2);
  REQUIRE(one.validate().empty());
  INFO("positions put back " << restores1.cells << " in " << restores1.steps << " steps");
  CHECK(restores1.steps > 0);  // the last resort, and its smoothing, did act
  CHECK(restores1.steps == restores2.steps);
  CHECK(restores1.cells == restores2.cells);
  REQUIRE(one.cell_slots() == two.cell_slots());
  REQUIRE(one.simplex_slots() == two.simplex_slots());
  for (CellIndex c = 0; c < one.cell_slots(); ++c) {
    REQUIRE(one.alive(c) == two.alive(c));
    if (!one.alive(c)) continue;
    for (int d = 0; d < 3; ++d) REQUIRE(one.position_data(c)[d] == two.position_data(c)[d]);
  }
  for (SimplexIndex s = 0; s < one.simplex_slots(); ++s) {
    REQUIRE(one.simplex_alive(s) == two.simplex_alive(s));
    if (one.simplex_alive(s)) REQUIRE(one.simplex(s) == two.simplex(s));
  }
}

TEST_CASE("3D: a physics blow-up stops the step naming the same cell for any thread count, the complex as it was",
          "[sim3d]") {
  // One cell is pushed with a force no integrator survives: its position and then its
  // neighbours' become non-finite. The stage names the first such cell in slot order and leaves
  // every position of the complex as the step found it (nothing half written).
  auto run = [](int threads, uint64_t& named, bool& unchanged) {
    Organism o(mesh3d::sphere(3.0, 300));
    o.resize(0, 0, 1);
    for (CellIndex c : o.complex.cells()) o.mass[c] = cell_mass(3, o.complex.radius(c));
    const std::vector<CellIndex> cells = o.complex.cells();
    const CellId target = o.complex.id(cells[cells.size() / 2]);
    std::vector<double> before(o.complex.position_data(0), o.complex.position_data(0) + 3 * o.complex.cell_slots());
    GenomeSpec g;
    g.dimensions = 3;
    g.dt = 0.02;
    g.genes = {"g"};
    g.kernel = [target](const SdsCells* c, const SdsGlobals*, const SdsOutputs* out, int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        out->gene_activity[0][i] = 0;
        out->growth[i] = 0;
        out->move_x[i] = c->id[i] == target ? 1e308 : 0.0;
        out->move_y[i] = out->move_z[i] = 0;
        out->divide[i] = out->die[i] = 0;
        out->become[i] = -1;
      }
    };
    Simulation sim(g, std::move(o), threads);
    REQUIRE_FALSE(sim.step());
    CHECK(sim.error().stage == "physics");
    CHECK(sim.error().message.find("non-finite") != std::string::npos);
    REQUIRE(sim.error().has_cell);
    named = sim.error().cell;
    const Complex& k = sim.organism().complex;
    unchanged = std::equal(before.begin(), before.end(), k.position_data(0));
  };
  uint64_t one = 0, two = 0;
  bool unchanged_one = false, unchanged_two = false;
  run(1, one, unchanged_one);
  run(2, two, unchanged_two);
  CHECK(one == two);
  CHECK(unchanged_one);
  CHECK(unchanged_two);
}
