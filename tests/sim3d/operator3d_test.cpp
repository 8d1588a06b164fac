// The 3D diffusion operator updated in place (diffusion::update_operator_3d, what the step uses
// on the CSR of its Adjacency3): equal to an independent reference (w_ij = (1/6) Σ l_kl cot θ_kl
// over the tetrahedra of edge ij, θ_kl the dihedral angle at the opposite edge kl; V_i a quarter
// of every incident volume), symmetric, bit-identical to build_operator_3d and for any thread
// count, and reusable across geometries without stale weights.
#include <catch2/catch.hpp>

#include "diffusion/diffusion.h"
#include "sim/adjacency3d.h"
#include "sim/thread_pool.h"
#include "topology3d/embryo3d.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <random>
#include <utility>

using namespace sds;

namespace {

struct Arrays {
  std::vector<double> x, y, z;
};

Arrays positions(const Complex& k, const Adjacency& a) {
  Arrays p;
  for (CellIndex c : a.live) {
    p.x.push_back(k.position_data(c)[0]);
    p.y.push_back(k.position_data(c)[1]);
    p.z.push_back(k.position_data(c)[2]);
  }
  return p;
}

// Reference: per tetrahedron and edge ij, (1/6) |kl| cot(dihedral at kl), by angles.
std::map<std::pair<int, int>, double> reference_weights(const Arrays& p, const std::vector<std::array<int32_t, 4>>& tets,
                                                        std::vector<double>& volume) {
  std::map<std::pair<int, int>, double> w;
  volume.assign(p.x.size(), 0.0);
  auto at = [&](int i) { return Eigen::Vector3d(p.x[static_cast<size_t>(i)], p.y[static_cast<size_t>(i)], p.z[static_cast<size_t>(i)]); };
  for (const auto& t : tets) {
    const double vol = std::abs((at(t[1]) - at(t[0])).dot((at(t[2]) - at(t[0])).cross(at(t[3]) - at(t[0])))) / 6;
    for (int c = 0; c < 4; ++c) volume[static_cast<size_t>(t[c])] += vol / 4;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        int k = -1, l = -1;
        for (int m = 0; m < 4; ++m)
          if (m != i && m != j) (k < 0 ? k : l) = m;
        const Eigen::Vector3d pk = at(t[k]), pl = at(t[l]), e = (pl - pk).normalized();
        // Dihedral angle at edge kl between the faces (k, l, i) and (k, l, j).
        Eigen::Vector3d ui = at(t[i]) - pk, uj = at(t[j]) - pk;
        ui -= ui.dot(e) * e;
        uj -= uj.dot(e) * e;
        const double cosine = ui.dot(uj) / (ui.norm() * uj.norm());
        const double sine = ui.cross(uj).norm() / (ui.norm() * uj.norm());
        const auto key = std::minmax(t[i], t[j]);
        w[{key.first, key.second}] += (pl - pk).norm() * cosine / sine / 6;
      }
  }
  for (auto& [edge, value] : w)
    if (value < 0) value = 0;
  return w;
}

}  // namespace

TEST_CASE("3D operator updated in place: reference weights, symmetric, same bits as the build and any thread count",
          "[sim3d][diffusion]") {
  // Over 4096 cells and tetrahedra: both passes have several chunks for the two threads.
  Complex k = mesh3d::sphere(10.0, 9000);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-0.08, 0.08);
  Adjacency a;
  Adjacency3 a3;
  a3.build(k, a);
  CHECK(a3.tet_offsets.empty());  // a first build: no places
  a3.build(k, a);                 // a build on the same cells: the places of every incidence
  REQUIRE(a3.tet_offsets.size() == a3.cell_tets.size());
  REQUIRE(a.cells() > 2 * kChunkCells);
  ThreadPool pool(2);
  diffusion::Operator op;
  op.cells = static_cast<int>(a.cells());
  op.row_start = a.row_start;
  op.neighbour = a.neighbour;
  diffusion::OperatorScratch3 scratch, visit_scratch, visit_serial_scratch;
  REQUIRE(a.cells() > kVisitChunkCells);  // several chunks of visits
  for (int round = 0; round < 3; ++round) {
    // A new geometry each round (the same CSR): nothing of the previous weights may survive.
    for (CellIndex c : a.live)
      for (int d = 0; d < 3; ++d) k.position_data(c)[d] += jitter(rng);
    const Arrays p = positions(k, a);
    diffusion::update_operator_3d(p.x, p.y, p.z, a3.tets, a3.tet_start, a3.cell_tets, op, scratch, &pool);
    diffusion::Operator serial = op;
    diffusion::update_operator_3d(p.x, p.y, p.z, a3.tets, a3.tet_start, a3.cell_tets, serial, scratch, nullptr);
    // With the places of the incidences' corners in their rows: the same bits.
    diffusion::Operator placed = op;
    diffusion::update_operator_3d(p.x, p.y, p.z, a3.tets, a3.tet_start, a3.cell_tets, placed, scratch, &pool,
                                  a3.tet_offsets);
    CHECK(placed.weight == op.weight);
    CHECK(placed.volume == op.volume);
    CHECK(placed.clamped_edges == op.clamped_edges);
    // As chunks of cells visiting their tetrahedra (lists named 5: the first round's call gathers,
    // the second builds the lists, the third keeps them), on the pool and serially: the same bits.
    diffusion::Operator visited = op, visited_serial = op;
    diffusion::update_operator_3d(p.x, p.y, p.z, a3.tets, a3.tet_start, a3.cell_tets, visited, visit_scratch, &pool,
                                  a3.tet_offsets, 5);
    diffusion::update_operator_3d(p.x, p.y, p.z, a3.tets, a3.tet_start, a3.cell_tets, visited_serial,
                                  visit_serial_scratch, nullptr, a3.tet_offsets, 5);
    CHECK(visit_scratch.lists == (round > 0 ? 5u : 0u));
    CHECK(visited.weight == op.weight);
    CHECK(visited.volume == op.volume);
    CHECK(visited.clamped_edges == op.clamped_edges);
    CHECK(visited.degenerate_simplices == op.degenerate_simplices);
    CHECK(visited_serial.weight == op.weight);
    CHECK(visited_serial.volume == op.volume);
    const diffusion::Operator built = diffusion::build_operator_3d(p.x, p.y, p.z, a3.tets);
    REQUIRE(built.row_start == op.row_start);
    REQUIRE(built.neighbour == op.neighbour);
    CHECK(built.weight == op.weight);
    CHECK(serial.weight == op.weight);
    CHECK(built.volume == op.volume);
    CHECK(serial.volume == op.volume);
    CHECK(built.clamped_edges == op.clamped_edges);
    CHECK(op.degenerate_simplices == 0);

    std::vector<double> volume;
    const auto reference = reference_weights(p, a3.tets, volume);
    REQUIRE(reference.size() * 2 == op.neighbour.size());
    int clamped = 0;
    double scale = 0;
    for (const auto& [edge, value] : reference) scale = std::max(scale, value);
    for (int i = 0; i < op.cells; ++i) {
      CHECK(op.volume[static_cast<size_t>(i)] == Approx(volume[static_cast<size_t>(i)]).epsilon(1e-12));
      for (int32_t e = op.row_start[i]; e < op.row_start[i + 1]; ++e) {
        const int j = op.neighbour[static_cast<size_t>(e)];
        const auto key = std::minmax(i, j);
        const double expected = reference.at({key.first, key.second});
        REQUIRE(op.weight[static_cast<size_t>(e)] == Approx(expected).margin(1e-10 * scale));
        // Symmetric, exactly: row j sums the same tetrahedra in the same order.
        const int32_t* cols = op.neighbour.data() + op.row_start[j];
        int32_t back = 0;
        while (cols[back] != i) ++back;
        REQUIRE(op.weight[static_cast<size_t>(op.row_start[j] + back)] == op.weight[static_cast<size_t>(e)]);
        clamped += i < j && expected == 0;
      }
    }
    CHECK(op.clamped_edges == clamped);
  }
  // A tetrahedron made flat (a corner onto another: zero volume), counted once by the visits as by
  // the gather though its corners lie in two chunks.
  {
    Arrays p = positions(k, a);
    std::size_t t = 0;
    while (static_cast<std::size_t>(a3.tets[t][0]) / kVisitChunkCells ==
           static_cast<std::size_t>(a3.tets[t][3]) / kVisitChunkCells)
      ++t;
    const auto from = static_cast<std::size_t>(a3.tets[t][0]), to = static_cast<std::size_t>(a3.tets[t][3]);
    p.x[to] = p.x[from], p.y[to] = p.y[from], p.z[to] = p.z[from];
    diffusion::Operator gathered = op, visited = op;
    diffusion::update_operator_3d(p.x, p.y, p.z, a3.tets, a3.tet_start, a3.cell_tets, gathered, scratch, &pool,
                                  a3.tet_offsets);
    diffusion::update_operator_3d(p.x, p.y, p.z, a3.tets, a3.tet_start, a3.cell_tets, visited, visit_scratch, &pool,
                                  a3.tet_offsets, 5);
    CHECK(gathered.degenerate_simplices >= 1);
    CHECK(visited.degenerate_simplices == gathered.degenerate_simplices);
    CHECK(visited.weight == gathered.weight);
    CHECK(visited.volume == gathered.volume);
  }
  // Another organism with new lists (named 6): gathered at the first call, then visited on lists
  // of its own.
  {
    Complex other = mesh3d::sphere(10.5, 9500);
    Adjacency b;
    Adjacency3 b3;
    b3.build(other, b);
    b3.build(other, b);
    REQUIRE(b3.tet_offsets.size() == b3.cell_tets.size());
    const Arrays p = positions(other, b);
    diffusion::Operator gathered, visited;
    gathered.cells = visited.cells = static_cast<int>(b.cells());
    gathered.row_start = visited.row_start = b.row_start;
    gathered.neighbour = visited.neighbour = b.neighbour;
    diffusion::update_operator_3d(p.x, p.y, p.z, b3.tets, b3.tet_start, b3.cell_tets, gathered, scratch, &pool,
                                  b3.tet_offsets);
    for (int call = 0; call < 2; ++call)
      diffusion::update_operator_3d(p.x, p.y, p.z, b3.tets, b3.tet_start, b3.cell_tets, visited, visit_scratch, &pool,
                                    b3.tet_offsets, 6);
    CHECK(visit_scratch.lists == 6);
    CHECK(visited.weight == gathered.weight);
    CHECK(visited.volume == gathered.volume);
  }
}

TEST_CASE("3D operator updated in place: a flat tetrahedron counts as degenerate and adds nothing", "[sim3d][diffusion]") {
  // Two tetrahedra on the face (0, 1, 2): apex 3 above, apex 4 in the plane (degenerate).
  const std::vector<double> x{0, 1, 0, 0.2, 0.3}, y{0, 0, 1, 0.2, 0.3}, z{0, 0, 0, 1, 0};
  const std::vector<std::array<int32_t, 4>> tets{{0, 1, 2, 3}, {0, 2, 1, 4}};
  const diffusion::Operator op = diffusion::build_operator_3d(x, y, z, tets);
  CHECK(op.degenerate_simplices == 1);
  CHECK(op.total_volume() == Approx(1.0 / 6).epsilon(1e-12));
  // Cell 4 only has the flat tetrahedron: zero weights, the tiny guard measure.
  for (int32_t e = op.row_start[4]; e < op.row_start[5]; ++e) CHECK(op.weight[static_cast<size_t>(e)] == 0);
  CHECK(op.volume[4] > 0);
  CHECK(op.volume[4] < 1e-9);
}
