// End-to-end collision test through the real Simulation (issue 4): a U-shaped organism from a
// mesh("outline") file whose two arms are pushed toward each other by an active `move` force.
// Without a collision response they pass through each other; with it no cell ends up inside a
// non-adjacent triangle and the boundary never crosses itself. Also: random divisions through
// the real step keep the valence bounds and the triangles well shaped.
#include <catch2/catch.hpp>

#include "mesh/fill.h"
#include "mesh/outline.h"
#include "sim/simulation.h"
#include "topology/topology2d.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

using namespace sds;

namespace {

// The U of the test, 12 wide and 11 high, arms 4 wide with a gap of 4 between them.
const char* kU =
    "# U: two arms joined at the bottom\n"
    "-6 -5\n6 -5\n6 6\n2 6\n2 -1\n-2 -1\n-2 6\n-6 6\n";

Organism make_organism(const mesh::Outline& outline, std::int64_t cells) {
  Organism org(mesh::fill(outline, cells));
  org.resize(0, 0, 0);
  for (CellIndex c : org.complex.cells()) org.mass[c] = cell_mass(2, org.complex.radius(c));
  return org;
}

// Every output entry written: nothing but an active force of `speed` toward x = 0 for the
// cells of the arms (y > y0), and optional division of a random subset.
struct Kernel {
  double speed = 0, y0 = 0;
  const double* divide_probability = nullptr;  // read every step (the test changes it)
  void operator()(const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t b, int64_t e) const {
    for (int64_t i = b; i < e; ++i) {
      o->growth[i] = 0;
      double f = c->y[i] > y0 ? (c->x[i] < 0 ? speed : -speed) : 0;
      o->move_x[i] = f;
      o->move_y[i] = 0;
      o->move_z[i] = 0;
      o->die[i] = 0;
      double u = double(sds_mix64(g->seed ^ sds_mix64(c->id[i] * 0x9e3779b97f4a7c15ULL + g->step)) >> 11) * 0x1p-53;
      o->divide[i] = divide_probability && u < *divide_probability;
      o->divide_x[i] = o->divide_y[i] = o->divide_z[i] = 0;
      o->become[i] = -1;
    }
  }
};

GenomeSpec genome(bool collisions, Kernel k) {
  GenomeSpec g;
  g.dt = 0.01;
  g.seed = 3;
  g.collisions = collisions;
  g.max_cells = 100000;
  g.kernel = k;
  return g;
}

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

// Cells strictly inside a triangle that is not adjacent to them (contains neither the cell nor
// one of its neighbours): the two parts of the organism interpenetrate.
std::size_t cells_inside_foreign_triangles(const Complex& k) {
  std::size_t count = 0;
  for (CellIndex c : k.cells()) {
    std::vector<CellIndex> nb = k.neighbours(c);
    nb.push_back(c);
    std::sort(nb.begin(), nb.end());
    const Eigen::Vector2d p = k.pos2(c);
    for (SimplexIndex s : k.simplices()) {
      const Simplex& t = k.simplex(s);
      bool adjacent = false;
      for (int i = 0; i < 3; ++i) adjacent |= std::binary_search(nb.begin(), nb.end(), t[i]);
      if (adjacent) continue;
      const Eigen::Vector2d a = k.pos2(t[0]), b = k.pos2(t[1]), q = k.pos2(t[2]);
      if (cross(b - a, p - a) > 0 && cross(q - b, p - b) > 0 && cross(a - q, p - q) > 0) {
        ++count;
        break;
      }
    }
  }
  return count;
}

// Pairs of boundary edges sharing no cell that intersect (the first one described in *what).
// count_local_folds: count instead the crossings of boundary edges whose cells are neighbours
// (a local fold of the boundary, not two parts passing through each other).
std::size_t boundary_crossings(const Complex& k, std::string* what, bool count_local_folds = false) {
  std::vector<std::array<CellIndex, 2>> edges;
  for (SimplexIndex s : k.simplices()) {
    const Simplex& t = k.simplex(s);
    for (int i = 0; i < 3; ++i) {
      CellIndex a = t[i], b = t[(i + 1) % 3];
      CellIndex face[2] = {a, b};
      if (k.simplices_containing(face, 2).size() == 1) edges.push_back({a, b});
    }
  }
  std::size_t count = 0;
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size(); ++j) {
      auto [a, b] = edges[i];
      auto [c, d] = edges[j];
      if (a == c || a == d || b == c || b == d) continue;
      const bool local = k.adjacent(a, c) || k.adjacent(a, d) || k.adjacent(b, c) || k.adjacent(b, d);
      if (local != count_local_folds) continue;
      Eigen::Vector2d p = k.pos2(a), q = k.pos2(b), r = k.pos2(c), s = k.pos2(d);
      double o1 = cross(q - p, r - p), o2 = cross(q - p, s - p), o3 = cross(s - r, p - r), o4 = cross(s - r, q - r);
      if (((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0))) {
        if (count++ == 0 && what) {
          auto at = [&](CellIndex x) {
            return "cell " + std::to_string(k.id(x)) + " (" + std::to_string(k.pos2(x).x()) + ", " + std::to_string(k.pos2(x).y()) + ")";
          };
          *what = at(a) + "-" + at(b) + " crosses " + at(c) + "-" + at(d);
        }
      }
    }
  return count;
}

struct Outcome {
  bool ran = true;
  std::string error;
  std::size_t worst_inside = 0, worst_crossings = 0, worst_local_folds = 0;
  std::string crossing;
  double gap = 0;  // final distance between the arms' inner boundaries at the top
  std::vector<std::string> invalid;
};

Outcome run_u(bool collisions, int steps) {
  mesh::Outline u;
  std::string err;
  REQUIRE(mesh::parse_outline(kU, "u.txt", u, &err));
  mesh::centre(u);
  Kernel kern;
  kern.speed = 3;
  kern.y0 = 0.5;  // the arms (the U's base spans y in [-5.5, -1.5] after centring)
  Simulation sim(genome(collisions, kern), make_organism(u, 260), 1);
  // The arms' cells (by id; no divisions here) near the top, on either side.
  std::set<CellId> left_arm, right_arm;
  for (CellIndex c : std::as_const(sim).organism().complex.cells()) {
    const Complex& k = std::as_const(sim).organism().complex;
    if (k.pos2(c).y() > 3) (k.pos2(c).x() < 0 ? left_arm : right_arm).insert(k.id(c));
  }
  Outcome out;
  for (int s = 0; s < steps; ++s) {
    if (!sim.step()) {
      out.ran = false;
      out.error = sim.error().stage + ": " + sim.error().message;
      break;
    }
    if (s % 50 == 49 || s + 1 == steps) {
      const Complex& k = std::as_const(sim).organism().complex;
      out.worst_inside = std::max(out.worst_inside, cells_inside_foreign_triangles(k));
      std::string what;
      std::size_t n = boundary_crossings(k, &what);
      if (n > out.worst_crossings) out.worst_crossings = n, out.crossing = what + " after step " + std::to_string(s + 1);
      out.worst_local_folds = std::max(out.worst_local_folds, boundary_crossings(k, nullptr, true));
    }
  }
  const Complex& k = std::as_const(sim).organism().complex;
  out.invalid = k.validate();
  double left = -INFINITY, right = INFINITY;
  for (CellIndex c : k.cells()) {
    if (left_arm.count(k.id(c))) left = std::max(left, k.pos2(c).x());
    if (right_arm.count(k.id(c))) right = std::min(right, k.pos2(c).x());
  }
  out.gap = right - left;
  return out;
}

}  // namespace

TEST_CASE("two lobes pushed together do not pass through each other", "[collision][sim]") {
  const int steps = 600;
  Outcome with = run_u(true, steps);
  INFO("with collisions: " << with.error << " inside " << with.worst_inside << ", crossings " << with.worst_crossings
                           << " " << with.crossing << ", local folds " << with.worst_local_folds << ", gap " << with.gap);
  REQUIRE(with.ran);
  CHECK(with.invalid.empty());
  CHECK(with.worst_inside == 0);
  CHECK(with.worst_crossings == 0);
  // The arms did meet (the force is strong enough), so the response was what kept them apart.
  CHECK(with.gap < 1.5);
}

TEST_CASE("without a collision response the same arms interpenetrate", "[collision][sim]") {
  // The control: the test above can fail. world.collisions = false.
  Outcome without = run_u(false, 600);
  INFO("without collisions: " << without.error << " inside " << without.worst_inside << ", crossings "
                              << without.worst_crossings << ", gap " << without.gap);
  // It must run to the end: a run that failed early would not show the arms passing through.
  REQUIRE(without.ran);
  CHECK(without.worst_inside > 0);
  CHECK(without.worst_crossings > 0);
  CHECK(without.gap < 0);
}

TEST_CASE("random divisions through the real step keep valence bounded and triangles shaped", "[collision][sim][valence]") {
  double probability = 0.01;
  Kernel kern;
  kern.divide_probability = &probability;
  Simulation sim(genome(true, kern), make_organism(mesh::disk_outline(6, 0.1), 200), 2);
  topo2d::ValenceBounds vb;
  int steps = 0;
  double worst_low = 0;
  auto step_and_check = [&] {
    bool ok = sim.step();
    INFO("step " << steps << ": " << sim.error().stage << " " << sim.error().message);
    REQUIRE(ok);
    ++steps;
    // Every step ends within the valence bounds (spec §5 step 6), divisions or not.
    mesh::Quality q = mesh::measure(std::as_const(sim).organism().complex);
    INFO("valence interior " << q.min_valence_interior << ".." << q.max_valence_interior << ", boundary "
                             << q.min_valence_boundary << ".." << q.max_valence_boundary);
    REQUIRE(int(q.max_valence_interior) <= vb.max_interior);
    REQUIRE(int(q.max_valence_boundary) <= vb.max_boundary);
    // The lower bound: no flip of the mesh stage takes a cell below it, and repair raises cells
    // that a division or death left below it when some flip can (not always possible at once).
    std::size_t low = 0, cells = 0;
    for (CellIndex c : std::as_const(sim).organism().complex.cells()) {
      bool boundary;
      int val = topo2d::valence_of(std::as_const(sim).organism().complex, c, &boundary);
      low += !boundary && val < vb.min_interior;
      ++cells;
    }
    worst_low = std::max(worst_low, double(low) / double(cells));
    REQUIRE(int(q.min_valence_interior) >= 3);
  };
  while (std::as_const(sim).organism().complex.cell_count() < 2000 && steps < 2000) step_and_check();
  // Then the tissue relaxes without divisions: triangles are well shaped again.
  probability = 0;
  for (int i = 0; i < 100; ++i) step_and_check();
  const Complex& k = std::as_const(sim).organism().complex;
  INFO("cells " << k.cell_count() << " after " << steps << " steps");
  REQUIRE(k.cell_count() >= 2000);
  auto v = k.validate();
  REQUIRE(v.empty());
  mesh::Quality q = mesh::measure(k);
  INFO("valence interior " << q.min_valence_interior << ".." << q.max_valence_interior << ", boundary "
                           << q.min_valence_boundary << ".." << q.max_valence_boundary << ", min angle "
                           << q.min_angle << ", mean min angle " << q.mean_min_angle);
  INFO("largest fraction of interior cells below the lower bound in a step: " << worst_low);
  CHECK(worst_low < 0.005);
  CHECK(int(q.max_valence_interior) <= vb.max_interior);
  CHECK(int(q.max_valence_boundary) <= vb.max_boundary);
  // The worst triangle, for the message.
  std::string worst;
  double worst_angle = 180;
  for (SimplexIndex s : k.simplices()) {
    const Simplex& t = k.simplex(s);
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d p = k.pos2(t[i]), u = k.pos2(t[(i + 1) % 3]) - p, w = k.pos2(t[(i + 2) % 3]) - p;
      double a = std::atan2(std::abs(cross(u, w)), u.dot(w)) * 180 / M_PI;
      if (a < worst_angle) {
        worst_angle = a;
        worst.clear();
        for (int j = 0; j < 3; ++j)
          worst += "(" + std::to_string(k.pos2(t[j]).x()) + ", " + std::to_string(k.pos2(t[j]).y()) + (k.on_boundary(t[j]) ? ", boundary" : "") +
                   ", valence " + std::to_string(k.valence(t[j])) + ") ";
      }
    }
  }
  // Known limit: a few cells that physics leaves pressed together form needles that no flip
  // improves (their short edge touches the boundary); the step keeps them valid, and they are
  // rare.
  std::size_t thin = 0;
  for (SimplexIndex s : k.simplices()) thin += topo2d::is_flat(k, s);
  INFO("worst triangle " << worst << "; flat triangles " << thin << " of " << k.simplex_count());
  CHECK(double(thin) < 0.03 * double(k.simplex_count()));
  CHECK(q.mean_min_angle >= 35.0);
}
