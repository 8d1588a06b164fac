// The step's machinery (issue 4): the compact connectivity agrees with the complex, the
// chunked solver and the whole step give the same bits for any thread count, and skipping
// connectivity rebuilds when nothing changed is invisible in the results.
#include <catch2/catch.hpp>

#include "diffusion/diffusion.h"
#include "mesh/embryo.h"
#include "meshes.h"
#include "sim/adjacency.h"
#include "sim/simulation.h"
#include "sim/thread_pool.h"
#include "topology/topology2d.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <cmath>
#include <random>
#include <thread>

using namespace sds;

namespace {

// Runs the chunks on two threads, the second half first: any dependence of a result on the
// order or the thread that runs a chunk shows.
class ReversedRunner final : public ChunkRunner {
 public:
  void run(std::size_t chunks, const std::function<void(std::size_t)>& body) override {
    std::thread other([&] {
      for (std::size_t c = chunks; c-- > chunks / 2;) body(c);
    });
    for (std::size_t c = chunks / 2; c-- > 0;) body(c);
    other.join();
  }
};

// A disk with random divisions and deaths: recycled slots, boundary and interior changes.
Complex scrambled_disk(std::uint64_t seed) {
  Complex k = mesh::disk_embryo(9, 1.0, 0.2, seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI);
  for (int op = 0; op < 300; ++op) {
    std::vector<CellIndex> cells = k.cells();
    CellIndex c = cells[rng() % cells.size()];
    if (rng() % 4 == 0 && k.cell_count() > 20) {
      topo2d::kill(k, c);
    } else {
      const double a = angle(rng);
      topo2d::divide(k, c, Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  REQUIRE(k.validate().empty());
  return k;
}

double area2(const Complex& k, CellIndex a, CellIndex b, CellIndex c) {
  const double* p = k.position_data(a);
  const double* q = k.position_data(b);
  const double* r = k.position_data(c);
  return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
}

}  // namespace

TEST_CASE("Adjacency agrees with the complex: neighbours, boundary, edges and their opposite cells", "[sim][step]") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Complex k = scrambled_disk(seed);
    Adjacency adj;
    adj.build(k);
    REQUIRE(adj.live == k.cells());
    REQUIRE(adj.triangles.size() == k.simplex_count());
    // The triangles: the complex's, each once with its corners in the complex's order (so
    // counter-clockwise), grouped by their smallest cell in increasing order.
    std::vector<std::array<CellIndex, 3>> listed, stored;
    std::int32_t last_smallest = -1;
    for (const auto& t : adj.triangles) {
      listed.push_back({adj.live[t[0]], adj.live[t[1]], adj.live[t[2]]});
      const std::int32_t smallest = std::min({t[0], t[1], t[2]});
      CHECK(smallest >= last_smallest);
      last_smallest = smallest;
    }
    for (SimplexIndex s = 0; s < k.simplex_slots(); ++s)
      if (k.simplex_alive(s)) stored.push_back({k.simplex(s)[0], k.simplex(s)[1], k.simplex(s)[2]});
    std::sort(listed.begin(), listed.end());
    std::sort(stored.begin(), stored.end());
    CHECK(listed == stored);
    std::size_t boundary_edges = 0;
    for (std::size_t i = 0; i < adj.cells(); ++i) {
      const CellIndex c = adj.live[i];
      REQUIRE(adj.compact_of[c] == static_cast<std::int32_t>(i));
      std::vector<CellIndex> mine;
      for (std::int32_t e = adj.row_start[i]; e < adj.row_start[i + 1]; ++e) mine.push_back(adj.live[adj.neighbour[e]]);
      REQUIRE(mine == k.neighbours(c));
      REQUIRE(static_cast<bool>(adj.on_boundary[i]) == k.on_boundary(c));
    }
    REQUIRE(std::is_sorted(adj.edges.begin(), adj.edges.end()));
    REQUIRE(adj.edges.size() == adj.neighbour.size() / 2);
    for (std::size_t e = 0; e < adj.edges.size(); ++e) {
      const auto [a, b] = adj.edges[e];
      REQUIRE(a < b);
      const auto [c, d] = adj.opposite[e];
      REQUIRE((c >= 0 || d >= 0));
      const CellIndex sa = adj.live[a], sb = adj.live[b];
      if (c >= 0) CHECK(area2(k, sa, sb, adj.live[c]) > 0);  // (a, b, c) counter-clockwise
      if (d >= 0) CHECK(area2(k, sb, sa, adj.live[d]) > 0);  // (b, a, d) counter-clockwise
      if (c < 0 || d < 0) {
        REQUIRE(boundary_edges < adj.boundary_edges.size());
        CHECK(adj.boundary_edges[boundary_edges++] == adj.edges[e]);
      }
    }
    CHECK(boundary_edges == adj.boundary_edges.size());
    // Per-cell incidence: the k-th neighbour's edge, and the triangles in increasing order.
    for (std::size_t i = 0; i < adj.cells(); ++i) {
      for (std::int32_t j = adj.row_start[i]; j < adj.row_start[i + 1]; ++j) {
        const auto& edge = adj.edges[static_cast<std::size_t>(adj.cell_edges[j] >> 1)];
        CHECK(edge[adj.cell_edges[j] & 1] == static_cast<std::int32_t>(i));
        CHECK(edge[1 - (adj.cell_edges[j] & 1)] == adj.neighbour[j]);
      }
      for (std::int32_t j = adj.triangle_start[i]; j < adj.triangle_start[i + 1]; ++j) {
        CHECK(adj.triangles[static_cast<std::size_t>(adj.cell_triangles[j] / 3)][adj.cell_triangles[j] % 3] ==
              static_cast<std::int32_t>(i));
        if (j > adj.triangle_start[i]) CHECK(adj.cell_triangles[j - 1] < adj.cell_triangles[j]);
      }
    }
    CHECK(adj.triangle_start.back() == static_cast<std::int32_t>(3 * adj.triangles.size()));
    CHECK(boundary_edges > 0);
  }
}

TEST_CASE("The diffusion solve gives the same bits whatever runs its chunks", "[sim][step][diffusion]") {
  const test::Mesh2 m = test::grid(120, 90, 1.0, 0.25, 4, true);  // 10800 cells: three chunks
  const diffusion::Operator op = diffusion::build_operator_2d(m.x, m.y, m.triangles);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> start(static_cast<std::size_t>(op.cells));
  for (double& v : start) v = u(rng);
  for (double d : {0.1, 10.0}) {
    diffusion::Diffuser serial, reversed, pooled;
    ReversedRunner backwards;
    ThreadPool pool(3);
    reversed.runner = &backwards;
    pooled.runner = &pool;
    std::vector<double> a = start, b = start, c = start;
    diffusion::StepReport ra, rb, rc;
    for (int step = 0; step < 3; ++step) {
      ra = serial.step(op, a, {}, {d, 0.05}, 0.5);
      rb = reversed.step(op, b, {}, {d, 0.05}, 0.5);
      rc = pooled.step(op, c, {}, {d, 0.05}, 0.5);
    }
    CHECK(ra.iterations > 1);
    CHECK(ra.iterations == rb.iterations);
    CHECK(ra.iterations == rc.iterations);
    CHECK(a == b);
    CHECK(a == c);
  }
}

TEST_CASE("update_operator_2d on a kept CSR equals a fresh build", "[sim][step][diffusion]") {
  test::Mesh2 m = test::grid(20, 15, 1.0, 0.2, 5);
  diffusion::Operator kept = diffusion::build_operator_2d(m.x, m.y, m.triangles);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < m.x.size(); ++i) {
      m.x[i] += u(rng);
      m.y[i] += u(rng);
    }
    diffusion::update_operator_2d(m.x, m.y, m.triangles, kept);
    const diffusion::Operator fresh = diffusion::build_operator_2d(m.x, m.y, m.triangles);
    diffusion::Operator indexed = kept;
    std::vector<std::array<std::int32_t, 6>> entries;
    diffusion::index_triangles_2d(m.triangles, indexed, entries);
    diffusion::update_operator_2d(m.x, m.y, m.triangles, indexed, entries);
    CHECK(indexed.weight == fresh.weight);
    CHECK(indexed.volume == fresh.volume);
    CHECK(kept.row_start == fresh.row_start);
    CHECK(kept.neighbour == fresh.neighbour);
    CHECK(kept.weight == fresh.weight);
    CHECK(kept.volume == fresh.volume);
    CHECK(kept.clamped_edges == fresh.clamped_edges);
  }
}

TEST_CASE("update_operator_2d from the cells' incidence on threads equals the serial update bit for bit",
          "[sim][step][diffusion]") {
  test::Mesh2 m = test::grid(120, 90, 1.0, 0.25, 4, true);  // 10800 cells, 21k triangles: several chunks
  const diffusion::Operator built = diffusion::build_operator_2d(m.x, m.y, m.triangles);
  std::vector<std::array<std::int32_t, 6>> entries;
  diffusion::index_triangles_2d(m.triangles, built, entries);
  // Each cell's triangles, increasing, as 3·triangle + corner (what sim::Adjacency keeps).
  const std::size_t n = m.x.size();
  std::vector<std::int32_t> start(n + 1, 0), items(3 * m.triangles.size());
  for (const auto& t : m.triangles)
    for (std::int32_t v : t) ++start[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int corner = 0; corner < 3; ++corner)
      items[static_cast<std::size_t>(fill[static_cast<std::size_t>(m.triangles[t][corner])]++)] =
          static_cast<std::int32_t>(3 * t + corner);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.12, 0.12);
  ReversedRunner backwards;
  ThreadPool pool(3);
  // The places from the incidence, on any runner, are the search's entries: cell i at corner a
  // of triangle t holds (i, t[a+1]) at entries[t][2(a+2)] and (i, t[a+2]) at entries[t][2(a+1)+1].
  std::vector<std::array<std::int32_t, 2>> expected(items.size());
  for (std::size_t q = 0; q < items.size(); ++q) {
    const std::size_t t = static_cast<std::size_t>(items[q]) / 3, a = static_cast<std::size_t>(items[q]) % 3;
    expected[q] = {entries[t][2 * ((a + 2) % 3)], entries[t][2 * ((a + 1) % 3) + 1]};
  }
  std::vector<std::array<std::int32_t, 2>> places;
  for (ChunkRunner* runner : {static_cast<ChunkRunner*>(nullptr), static_cast<ChunkRunner*>(&backwards),
                              static_cast<ChunkRunner*>(&pool)}) {
    diffusion::index_incidence_2d(m.triangles, start, items, built, places, runner);
    CHECK(places == expected);
  }
  int clamped_seen = 0;
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < n; ++i) {  // large enough that some weights go negative
      m.x[i] += u(rng);
      m.y[i] += u(rng);
    }
    m.x[m.triangles[7][0]] = m.x[m.triangles[7][1]];  // one degenerate triangle
    m.y[m.triangles[7][0]] = m.y[m.triangles[7][1]];
    diffusion::Operator serial = built;
    diffusion::update_operator_2d(m.x, m.y, m.triangles, serial, entries);
    clamped_seen += serial.clamped_edges;
    for (ChunkRunner* runner : {static_cast<ChunkRunner*>(nullptr), static_cast<ChunkRunner*>(&backwards),
                                static_cast<ChunkRunner*>(&pool)}) {
      diffusion::Operator gathered = built;
      diffusion::OperatorScratch2 scratch;
      diffusion::update_operator_2d(m.x, m.y, m.triangles, start, items, places, gathered, scratch, runner);
      CHECK(gathered.weight == serial.weight);
      CHECK(gathered.volume == serial.volume);
      CHECK(gathered.clamped_edges == serial.clamped_edges);
      CHECK(gathered.degenerate_simplices == serial.degenerate_simplices);
    }
    CHECK(serial.degenerate_simplices >= 1);
  }
  CHECK(clamped_seen > 0);  // the clamp path was exercised
}

namespace {

// A jittered grid's operator with random values in [0, 1] and sources in [shift, shift + scale).
struct Field {
  diffusion::Operator op;
  std::vector<double> p, source;
};
Field random_field(int columns, int rows, unsigned seed, double scale, double shift) {
  const test::Mesh2 m = test::grid(columns, rows, 1.0, 0.25, 4, true);
  Field f{diffusion::build_operator_2d(m.x, m.y, m.triangles), {}, {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  f.p.resize(static_cast<std::size_t>(f.op.cells));
  f.source.resize(f.p.size());
  for (double& v : f.p) v = u(rng);
  for (double& v : f.source) v = scale * u(rng) + shift;
  return f;
}

}  // namespace

TEST_CASE("A protein that does not diffuse is solved exactly, cell by cell", "[sim][step][diffusion]") {
  const auto [op, p, source] = random_field(30, 20, 6, 20, -10);  // some cells leave [0, 1]: clamped
  const std::size_t n = p.size();
  diffusion::Diffuser solver;
  for (double decay : {0.0, 0.3}) {
    std::vector<double> got = p;
    const diffusion::StepReport r = solver.step(op, got, source, {0.0, decay}, 0.1);
    CHECK(r.iterations == 0);
    CHECK(r.clamped_cells > 0);
    for (std::size_t i = 0; i < n; ++i) CHECK(got[i] == std::clamp((p[i] + 0.1 * source[i]) / (1 + 0.1 * decay), 0.0, 1.0));
  }
}

TEST_CASE("A diffusion solve's first iterate changes only its iteration count", "[sim][step][diffusion]") {
  const auto [op, start, source] = random_field(60, 40, 5, 0.1, -0.05);
  const std::size_t n = start.size();
  const diffusion::Protein protein{2.0, 0.1};
  diffusion::Diffuser solver;
  std::vector<double> plain = start;
  const diffusion::StepReport from_old = solver.step(op, plain, source, protein, 0.2);
  // Started from the answer itself, nothing is left to do.
  std::vector<double> again = start;
  const diffusion::StepReport from_answer = solver.step(op, again, source, protein, 0.2, plain);
  CHECK(from_answer.iterations <= 1);
  CHECK(from_old.iterations > 3);
  // Started far off, the solve still reaches the same values.
  std::vector<double> far(n, 0.5), third = start;
  const diffusion::StepReport from_far = solver.step(op, third, source, protein, 0.2, far);
  CHECK(from_far.iterations > 0);
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(again[i] == Approx(plain[i]).margin(1e-10));
    CHECK(third[i] == Approx(plain[i]).margin(1e-10));
  }
}

namespace {

// A hand-written kernel (the ABI without the compiler): protein 0 is produced on the left
// and read by neighbours; cells grow where it is present, divide when large (along x, or
// without a direction), a few die, and cells on the boundary push outwards.
void test_kernel(const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t begin, int64_t end) {
  for (int64_t i = begin; i < end; ++i) {
    double around = 0;
    for (int32_t e = c->nbr_begin[i]; e < c->nbr_begin[i + 1]; ++e) around += c->protein[0][c->nbr_index[e]];
    const int32_t valence = c->nbr_begin[i + 1] - c->nbr_begin[i];
    const double mean = valence ? around / valence : 0.0;
    const uint64_t h = sds_mix64(c->id[i] ^ (g->step * 0x9e3779b97f4a7c15ULL) ^ g->seed);
    const double rnd = static_cast<double>(h >> 11) * 0x1.0p-53;
    o->gene_activity[0][i] = mean;
    o->protein_rate[0][i] = c->x[i] < -3 ? 1.0 : -0.1 * c->protein[0][i];
    o->growth[i] = 0.2 * mean;
    o->move_x[i] = c->on_boundary[i] ? 0.02 * c->x[i] : 0.0;
    o->move_y[i] = c->on_boundary[i] ? 0.02 * c->y[i] : 0.0;
    o->move_z[i] = 0;
    o->divide[i] = c->radius[i] > 0.55;
    o->divide_x[i] = rnd < 0.5 ? 1.0 : 0.0;
    o->divide_y[i] = 0;
    o->divide_z[i] = 0;
    o->die[i] = rnd > 0.999;
    o->become[i] = -1;
    o->state_value[0][i] = c->volume[i];
    o->state_set[0][i] = 1;
    o->protein_value[0][i] = 0;
    o->protein_set[0][i] = 0;
  }
}

GenomeSpec test_genome() {
  GenomeSpec g;
  g.dt = 0.02;
  g.seed = 11;
  g.proteins = {{"A", 0.3, 0.02}};
  g.states = {"vol"};
  g.genes = {"g"};
  g.kernel = test_kernel;
  return g;
}

Organism test_organism(double radius = 12) {
  Organism o(mesh::disk_embryo(radius, 1.0, 0.1, 5));
  o.resize(1, 1, 1);
  for (CellIndex c : o.complex.cells()) {
    o.protein[0][c] = o.complex.position_data(c)[0] < -3 ? 1.0 : 0.0;
    o.mass[c] = cell_mass(2, o.complex.radius(c));
  }
  return o;
}

uint64_t run(int threads, int steps, bool rebuild_every_step, double radius = 12) {
  Simulation sim(test_genome(), test_organism(radius), threads);
  for (int s = 0; s < steps; ++s) {
    if (rebuild_every_step) (void)sim.organism();  // mutable access: the connectivity is rebuilt
    const bool ok = sim.step();
    INFO("step " << s << ": " << sim.error().stage << ": " << sim.error().message);
    REQUIRE(ok);
  }
  REQUIRE(sim.organism().complex.validate().empty());
  return sim.state_hash();
}

}  // namespace

TEST_CASE("The step is bit-identical for any thread count and with connectivity rebuilt every step", "[sim][step]") {
  const int steps = 60;
  const uint64_t one = run(1, steps, false);
  CHECK(run(2, steps, false) == one);
  CHECK(run(3, steps, false) == one);
  CHECK(run(1, steps, true) == one);
  // ... and the organism did change its topology on the way (divisions), so the check has teeth.
  Simulation sim(test_genome(), test_organism(), 1);
  const std::size_t before = sim.organism().complex.cell_count();
  for (int s = 0; s < steps; ++s) REQUIRE(sim.step());
  CHECK(sim.organism().complex.cell_count() != before);
}

TEST_CASE("The step is bit-identical for any thread count when the work really is split into chunks", "[sim][step]") {
  // A disk of radius 70 has ~17,000 cells: every parallel section (kernel ranges, diffusion
  // rows, physics terms) has several chunks, so 2 and 3 threads do run them concurrently.
  const Organism big = test_organism(70);
  REQUIRE(chunk_count(big.complex.cell_count()) >= 4);
  const int steps = 8;
  const uint64_t one = run(1, steps, false, 70);
  CHECK(run(2, steps, false, 70) == one);
  CHECK(run(3, steps, false, 70) == one);
}

TEST_CASE("An exception in a chunk reaches the caller after every thread stopped; the pool stays usable",
          "[sim][step][pool]") {
  ThreadPool pool(3);
  for (int round = 0; round < 20; ++round) {
    std::vector<std::atomic<int>> calls(64);
    CHECK_THROWS_AS(pool.run(64,
                             [&](std::size_t c) {
                               ++calls[c];
                               if (c == 17) throw std::runtime_error("chunk 17");
                             }),
                    std::runtime_error);
    for (const auto& n : calls) CHECK(n.load() <= 1);
    CHECK(calls[17].load() == 1);
    std::vector<int> seen(64, 0);
    pool.run(64, [&](std::size_t c) { ++seen[c]; });  // distinct elements: no race
    CHECK(std::count(seen.begin(), seen.end(), 1) == 64);
  }
}

namespace {
// Cell i does nothing: no production (of `proteins` proteins), growth, movement or action.
void idle(const SdsOutputs* o, int64_t i, int proteins) {
  o->gene_activity[0][i] = 0;
  for (int p = 0; p < proteins; ++p) {
    o->protein_rate[p][i] = 0;
    o->protein_value[p][i] = 0;
    o->protein_set[p][i] = 0;
  }
  o->growth[i] = 0;
  o->move_x[i] = o->move_y[i] = o->move_z[i] = 0;
  o->divide[i] = 0;
  o->divide_x[i] = o->divide_y[i] = o->divide_z[i] = 0;
  o->die[i] = 0;
  o->become[i] = -1;
  o->state_value[0][i] = 0;
  o->state_set[0][i] = 0;
}

// Nothing but a protein diffusing.
void diffusion_only_kernel(const SdsCells*, const SdsGlobals*, const SdsOutputs* o, int64_t begin, int64_t end) {
  for (int64_t i = begin; i < end; ++i) idle(o, i, 1);
}
}  // namespace

TEST_CASE("protein_amount (stats.csv's totals) is the amount pure diffusion conserves", "[sim][step][diffusion]") {
  GenomeSpec g = test_genome();
  g.kernel = diffusion_only_kernel;
  g.proteins = {{"A", 0.5, 0.0}};
  g.spring = 0;  // no forces: the geometry, and so every cell's dual measure, stays put
  g.volume = 0;
  Simulation sim(g, test_organism(), 1);
  // The first step's mesh maintenance makes the jittered embryo Delaunay (flips change the
  // dual measures); from then on the geometry stays put.
  REQUIRE(sim.step());
  const double before = sim.protein_amount(0);
  REQUIRE(before > 1);
  for (int s = 0; s < 30; ++s) REQUIRE(sim.step());
  CHECK(sim.protein_amount(0) == Approx(before).epsilon(1e-12));
  // ... while the protein did spread from x < -3 (the check is not about a frozen field).
  const Simulation& done = sim;
  std::size_t reached = 0;
  for (CellIndex c : done.organism().complex.cells())
    reached += done.organism().complex.position_data(c)[0] > -2.5 && done.organism().protein[0][c] > 1e-3;
  CHECK(reached > 5);
}

namespace {
// Two proteins that only diffuse (rates 0); with g_nan_protein 0 or 1, that protein's rate is
// NaN in the cells whose id ends in 999.
int g_nan_protein = -1;
void two_protein_kernel(const SdsCells* c, const SdsGlobals*, const SdsOutputs* o, int64_t begin, int64_t end) {
  for (int64_t i = begin; i < end; ++i) {
    idle(o, i, 2);
    if (g_nan_protein >= 0 && c->id[i] % 1000 == 999) o->protein_rate[g_nan_protein][i] = std::nan("");
  }
}

Simulation two_protein_simulation(double d0, double c0, double d1, double c1) {
  GenomeSpec g = test_genome();
  g.kernel = two_protein_kernel;
  g.proteins = {{"A", d0, c0}, {"B", d1, c1}};
  g.spring = 0;
  g.volume = 0;
  Organism o(mesh::disk_embryo(40, 1.0, 0.1, 5));
  o.resize(2, 1, 1);
  for (CellIndex c : o.complex.cells()) {
    const double x = o.complex.position_data(c)[0];
    o.protein[0][c] = x < -10 ? 1.0 : 0.0;
    o.protein[1][c] = x > 10 ? 0.8 : 0.0;
    o.mass[c] = cell_mass(2, o.complex.radius(c));
  }
  return Simulation(g, std::move(o), 2);
}
}  // namespace

TEST_CASE("Two proteins solved together on an organism of several row chunks each keep their amount",
          "[sim][step][diffusion]") {
  // Over 4096 cells the solver's per-chunk sums of the proteins lie side by side: each
  // protein's amount correction must come from its own (it once came partly from the clamp
  // counts of the protein stored before it: the second protein was shifted and clamped).
  Simulation sim = two_protein_simulation(0.5, 0.0, 0.2, 0.0);
  REQUIRE(sim.step());
  const Simulation& s = sim;
  REQUIRE(chunk_count(s.organism().complex.cell_count()) > 1);
  const double a = sim.protein_amount(0), b = sim.protein_amount(1);
  REQUIRE(a > 10);
  REQUIRE(b > 10);
  for (int step = 0; step < 5; ++step) REQUIRE(sim.step());
  CHECK(sim.protein_amount(0) == Approx(a).epsilon(1e-12));
  CHECK(sim.protein_amount(1) == Approx(b).epsilon(1e-12));
  double most = 0;
  for (CellIndex c : s.organism().complex.cells()) most = std::max(most, s.organism().protein[1][c]);
  CHECK(most <= 0.8);  // diffusion from 0.8 never raises a value above it
}

TEST_CASE("A non-finite production rate stops the step in the proteins stage, naming the first such cell",
          "[sim][step][diffusion]") {
  // For a protein that diffuses (checked in the pass that gathers the rates) and for one that
  // neither diffuses nor decays (checked on its own): the same stage, message and cell.
  for (const bool moves : {true, false}) {
    INFO((moves ? "diffusing" : "inert") << " protein");
    g_nan_protein = 1;
    Simulation sim = moves ? two_protein_simulation(0.5, 0.0, 0.2, 0.1) : two_protein_simulation(0.5, 0.0, 0.0, 0.0);
    // A dead cell before it: the compact cells no longer match the slots (the slot is named).
    REQUIRE(topo2d::kill(sim.organism().complex, 500));
    const bool ok = sim.step();
    g_nan_protein = -1;
    REQUIRE(!ok);
    CHECK(sim.error().stage == "proteins");
    CHECK(sim.error().message == "protein 'B' has a non-finite rate");
    CHECK(sim.error().has_cell);
    CHECK(sim.error().cell == 999);  // the lowest id (the first live slot) with a NaN rate
  }
}

TEST_CASE("A settled organism's physics reuses the last step's lists, with the same bits", "[sim][step]") {
  // Springs on, nothing grows or moves: after the first steps the topology stays, so most
  // physics stages reuse the per-incidence tables the last one built. The same run with the
  // connectivity rebuilt every step (a new adjacency version, no reuse) must end in the same
  // state, bit for bit.
  auto run_settled = [](bool rebuild_every_step, std::int64_t* reused) {
    GenomeSpec g = test_genome();
    g.kernel = diffusion_only_kernel;
    Simulation sim(g, test_organism(), 2);
    for (int s = 0; s < 40; ++s) {
      if (rebuild_every_step) (void)sim.organism();  // mutable access: the connectivity is rebuilt
      REQUIRE(sim.step());
    }
    *reused = sim.physics_lists_reused();
    return sim.state_hash();
  };
  std::int64_t reused = 0, rebuilt = 0;
  const std::uint64_t a = run_settled(false, &reused), b = run_settled(true, &rebuilt);
  INFO("steps whose physics reused the last lists: " << reused << " of 40 (rebuilt every step: " << rebuilt << ")");
  CHECK(a == b);
  CHECK(rebuilt == 0);
  CHECK(reused >= 25);  // 30 measured: the first steps' Delaunay flips change the lists
}

TEST_CASE("The kernel stage computes the cells' volumes only for a genome that reads them", "[sim][step]") {
  // test_kernel stores the volume input in state "vol" and uses it for nothing else.
  GenomeSpec reads = test_genome(), skips = test_genome();
  skips.reads_volume = false;
  Simulation a(reads, test_organism(6), 2), b(skips, test_organism(6), 2);
  for (int s = 0; s < 5; ++s) {
    REQUIRE(a.step());
    REQUIRE(b.step());
  }
  const Simulation &va = a, &vb = b;  // const reads: no connectivity rebuild
  const Organism &oa = va.organism(), &ob = vb.organism();
  // Every cell's volume as the kernel saw it at the start of the last step (no division since:
  // the same cells), and zeros without it; everything else the same bits.
  Simulation c(reads, test_organism(6), 1);
  for (int s = 0; s < 4; ++s) REQUIRE(c.step());
  const std::vector<double> volumes = c.cell_volumes();
  const Simulation& vc = c;
  const Complex& kc = vc.organism().complex;
  int checked = 0;
  for (CellIndex cell : oa.complex.cells()) {
    CHECK(ob.state[0][cell] == 0.0);
    if (cell >= kc.cell_slots() || !kc.alive(cell) || kc.id(cell) != oa.complex.id(cell)) continue;
    CHECK(oa.state[0][cell] == volumes[cell]);
    CHECK(oa.state[0][cell] > 0);
    ++checked;
    for (int k = 0; k < 2; ++k) CHECK(oa.complex.position_data(cell)[k] == ob.complex.position_data(cell)[k]);
    CHECK(oa.protein[0][cell] == ob.protein[0][cell]);
  }
  CHECK(checked > 50);
}

TEST_CASE("action counts add up to the change in cells", "[sim][step]") {
  Simulation sim(test_genome(), test_organism(), 1);
  const auto before = static_cast<int64_t>(std::as_const(sim).organism().complex.cell_count());
  for (int s = 0; s < 60; ++s) REQUIRE(sim.step());
  const Simulation::ActionCounts& a = sim.action_counts();
  CHECK(a.divisions > 0);
  CHECK(a.deaths > 0);
  CHECK(static_cast<int64_t>(std::as_const(sim).organism().complex.cell_count()) - before == a.divisions - a.deaths);
  CHECK((a.refused_divisions + a.refused_deaths > 0) == (a.first_refused_step >= 0));
}

TEST_CASE("diffusion solves that stop early are counted, not hidden", "[sim][step][diffusion]") {
  GenomeSpec g = test_genome();
  g.kernel = diffusion_only_kernel;
  g.proteins = {{"A", 50.0, 0.0}};  // stiff: a full solve needs many iterations
  g.spring = g.volume = 0;
  Simulation full(g, test_organism(), 1);
  for (int s = 0; s < 3; ++s) REQUIRE(full.step());
  CHECK(full.diffusion_stats().unconverged == 0);
  CHECK(full.diffusion_stats().worst_residual <= Simulation::DiffusionStats::kUnconverged);
  CHECK(full.diffusion_stats().iterations > 3 * 2);
  Simulation capped(g, test_organism(), 1);
  capped.diffuser().max_iterations = 1;
  for (int s = 0; s < 3; ++s) REQUIRE(capped.step());
  CHECK(capped.diffusion_stats().unconverged == 3);
  CHECK(capped.diffusion_stats().worst_residual > Simulation::DiffusionStats::kUnconverged);
}
