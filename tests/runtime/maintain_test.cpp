// Movement by edge exchange, flat-triangle flips, valence bounds, and the maintenance stage.
#include "helpers.h"

#include "mesh/embryo.h"
#include "mesh/fill.h"
#include "mesh/random.h"
#include "topology/topology2d.h"

#include <chrono>
#include <cstdio>

using namespace sds;
using namespace sds::test;
namespace t2 = sds::topo2d;

namespace {

// The cell of k nearest to p.
CellIndex nearest(const Complex& k, const Eigen::Vector2d& p) {
  CellIndex best = kNone;
  double d = INFINITY;
  for (CellIndex c : k.cells())
    if ((k.pos2(c) - p).norm() < d) d = (k.pos2(c) - p).norm(), best = c;
  return best;
}

// A regular triangular lattice patch (rect_embryo sheared into equilateral triangles).
Complex hex_patch(int n) {
  Complex k = mesh::rect_embryo(n, n, 1.0);
  for (CellIndex c : k.cells()) {
    Eigen::Vector2d p = k.pos2(c);
    k.pos2(c) = Eigen::Vector2d(p.x() + 0.5 * p.y(), p.y() * std::sqrt(3.0) / 2);
  }
  // rect_embryo alternates diagonals; make every diagonal the short one by Delaunay flips.
  t2::balance(k);
  return k;
}

}  // namespace

TEST_CASE("valence_of counts neighbours and tells the boundary", "[runtime][maintain]") {
  Complex k = fan(7);
  bool b;
  CHECK(t2::valence_of(k, 0, &b) == 7);
  CHECK(!b);
  CHECK(t2::valence_of(k, 1, &b) == 3);
  CHECK(b);
  for (CellIndex c : k.cells()) CHECK(t2::valence_of(k, c) == int(k.valence(c)));
}

TEST_CASE("move: a cell moving across an edge exchanges it (Figure 24)", "[runtime][maintain][move]") {
  Complex k = hex_patch(8);
  require_valid(k);
  CellIndex c = nearest(k, Eigen::Vector2d(6, 3.5));
  REQUIRE(!k.on_boundary(c));
  const Eigen::Vector2d dir = Eigen::Vector2d(1, 0.3).normalized();
  CellIndex p, q;
  REQUIRE(sector(k, c, dir, p, q));
  // At rest the quadrilateral is far from non-Delaunay: no exchange, however it wants to move.
  CHECK(!t2::move_flip(k, c, dir));
  // Moved most of the way to the edge pq: the exchange happens before the triangle flattens.
  Eigen::Vector2d mid = 0.5 * (k.pos2(p) + k.pos2(q));
  k.pos2(c) = k.pos2(c) + 0.6 * (mid - k.pos2(c));
  require_valid(k);
  // Not when the force points elsewhere (backwards: the sector behind has a Delaunay edge).
  CHECK(!t2::move_flip(k, c, -dir));
  const std::vector<CellIndex> before = k.neighbours(c);
  REQUIRE(t2::move_flip(k, c, dir));
  require_valid(k);
  CHECK(!k.adjacent(p, q));
  // c's new neighbour is the cell across pq, ahead of it.
  std::vector<CellIndex> after = k.neighbours(c), gained;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(gained));
  REQUIRE(gained.size() == 1);
  CHECK((k.pos2(gained[0]) - k.pos2(c)).dot(dir) > 0);
  CHECK(k.adjacent(gained[0], p));
  CHECK(k.adjacent(gained[0], q));
  // Balancing with the move hysteresis keeps the exchange while c moves...
  std::vector<double> mx(k.cell_slots(), 0.0), my(k.cell_slots(), 0.0);
  mx[c] = dir.x(), my[c] = dir.y();
  t2::maintain(k, mx.data(), my.data(), mx.size());
  require_valid(k);
  CHECK(!k.adjacent(p, q));
  // ... and once it stops and steps back, the static balancing restores the Delaunay edge.
  k.pos2(c) = k.pos2(c) - 0.5 * (mid - k.pos2(c));
  t2::maintain(k);
  require_valid(k);
  CHECK(k.adjacent(p, q));
}

TEST_CASE("move: boundary and degenerate cases change nothing", "[runtime][maintain][move]") {
  Complex k = hex_patch(5);
  CellIndex corner = nearest(k, Eigen::Vector2d(0, 0));
  auto before = triangles(k);
  CHECK(!t2::move_flip(k, corner, Eigen::Vector2d(-1, -1).normalized()));  // points out of the organism
  CHECK(!t2::move_flip(k, corner, Eigen::Vector2d(0, 0)));
  CHECK(!t2::move_flip(k, corner, Eigen::Vector2d(NAN, 1)));
  CHECK(triangles(k) == before);
}

TEST_CASE("flat: a flattened triangle gets its longest edge exchanged", "[runtime][maintain][flat]") {
  // a b on the x axis, c just above their midpoint (a flat cap), d well below.
  Complex k(2);
  CellIndex a = k.add_cell(Eigen::Vector2d(-1, 0), 0.5), b = k.add_cell(Eigen::Vector2d(1, 0), 0.5);
  CellIndex c = k.add_cell(Eigen::Vector2d(0.1, 0.05), 0.5), d = k.add_cell(Eigen::Vector2d(0, -1), 0.5);
  SimplexIndex cap = k.add_triangle(a, b, c);
  k.add_triangle(b, a, d);
  require_valid(k);
  REQUIRE(t2::is_flat(k, cap));
  REQUIRE(t2::flip_flat(k, cap));
  require_valid(k);
  CHECK(k.adjacent(c, d));
  CHECK(!k.adjacent(a, b));
  for (SimplexIndex s : k.simplices()) CHECK(!t2::is_flat(k, s));
  // A well-shaped triangle is not flat; a flat one on the boundary has nothing to flip.
  Complex e(2);
  e.add_cell(Eigen::Vector2d(0, 0), 0.5), e.add_cell(Eigen::Vector2d(1, 0), 0.5), e.add_cell(Eigen::Vector2d(0.5, 0.8), 0.5);
  CHECK(!t2::is_flat(e, e.add_triangle(0, 1, 2)));
  Complex f(2);
  f.add_cell(Eigen::Vector2d(0, 0), 0.5), f.add_cell(Eigen::Vector2d(1, 0), 0.5), f.add_cell(Eigen::Vector2d(0.5, 0.01), 0.5);
  SimplexIndex lone = f.add_triangle(0, 1, 2);
  CHECK(t2::is_flat(f, lone));
  CHECK(!t2::flip_flat(f, lone));
}

TEST_CASE("valence: balance() brings an over-connected cell within the bound", "[runtime][maintain][valence]") {
  // A wheel of 13 spokes around an interior hub, inside a second ring (so the spokes' far
  // ends are interior too).
  Complex k(2);
  const int n = 13;
  k.add_cell(Eigen::Vector2d(0, 0), 0.5);
  for (int i = 0; i < n; ++i) k.add_cell(Eigen::Vector2d(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n)), 0.5);
  for (int i = 0; i < n; ++i)
    k.add_cell(Eigen::Vector2d(2 * std::cos(2 * M_PI * (i + 0.5) / n), 2 * std::sin(2 * M_PI * (i + 0.5) / n)), 0.5);
  for (int i = 0; i < n; ++i) {
    CellIndex r = 1 + i, r2 = 1 + (i + 1) % n, o = 1 + n + i;
    k.add_triangle(0, r, r2);
    k.add_triangle(r, o, r2);
    k.add_triangle(o, 1 + n + (i + 1) % n, r2);
  }
  require_valid(k);
  REQUIRE(k.valence(0) == 13);
  t2::ValenceBounds vb;
  int flips = t2::balance(k, 50, vb);
  require_valid(k);
  CHECK(flips > 0);
  CHECK(int(k.valence(0)) <= vb.max_interior);
  for (CellIndex c : k.cells()) {
    bool boundary;
    int v = t2::valence_of(k, c, &boundary);
    CHECK(v <= (boundary ? vb.max_boundary : vb.max_interior));
  }
  // A Delaunay flip is refused when it would break the bound: with max 5 nothing grows past 5.
  Complex h = hex_patch(6);
  for (CellIndex c : h.cells()) h.pos2(c) += Eigen::Vector2d(0.2 * std::sin(7.0 * c), 0.2 * std::cos(5.0 * c));
  t2::ValenceBounds tight{6, 4, 5, 2};
  t2::balance(h, 50, tight);
  require_valid(h);
  for (CellIndex c : h.cells()) {
    bool boundary;
    int v = t2::valence_of(h, c, &boundary);
    if (!boundary) CHECK(v <= 6);
  }
}

// Many random divisions (and some deaths) with maintenance and a smoothing pass standing in
// for the physics: valence stays within bounds and triangles stay well shaped.
TEST_CASE("valence and angles stay bounded under random divisions", "[runtime][maintain][valence]") {
  SplitMix64 rng(7);
  Complex k = mesh::disk(6, 150);
  t2::ValenceBounds vb;
  long divisions = 0;
  while (k.cell_count() < 3000) {
    std::vector<CellIndex> cells = k.cells();
    for (int i = 0; i < 40; ++i) {
      CellIndex c = cells[rng.below(cells.size())];
      double a = rng.uniform(0, 2 * M_PI);
      divisions += t2::divide(k, c, Eigen::Vector2d(std::cos(a), std::sin(a))).ok;
      if (rng.below(10) == 0) t2::kill(k, cells[rng.below(cells.size())]);
    }
    mesh::smooth(k, 2);
    t2::maintain(k);
  }
  for (int i = 0; i < 5; ++i) {
    mesh::smooth(k, 2);
    t2::maintain(k);
  }
  require_valid(k);
  mesh::Quality q = mesh::measure(k);
  INFO("divisions " << divisions << ", cells " << k.cell_count() << ", valence interior " << q.min_valence_interior
                    << ".." << q.max_valence_interior << ", boundary " << q.min_valence_boundary << ".."
                    << q.max_valence_boundary << ", min angle " << q.min_angle << ", mean min angle "
                    << q.mean_min_angle);
  CHECK(divisions > 2500);
  CHECK(int(q.max_valence_interior) <= vb.max_interior);
  CHECK(int(q.min_valence_interior) >= vb.min_interior);
  CHECK(int(q.max_valence_boundary) <= vb.max_boundary);
  CHECK(q.mean_min_angle >= 35.0);
  // The smoothing that stands in for the physics moves interior cells only, so triangles on
  // the boundary can get thin; away from it the triangles stay well shaped.
  CHECK(q.min_angle >= 2.5);  // measured 3.3
  double interior_min = 180;
  for (SimplexIndex s : k.simplices()) {
    const Simplex& t = k.simplex(s);
    if (k.on_boundary(t[0]) || k.on_boundary(t[1]) || k.on_boundary(t[2])) continue;
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d p = k.pos2(t[i]), u = k.pos2(t[(i + 1) % 3]) - p, v = k.pos2(t[(i + 2) % 3]) - p;
      interior_min = std::min(interior_min, std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v)) * 180 / M_PI);
    }
  }
  INFO("interior min angle " << interior_min);
  CHECK(interior_min >= 10.0);  // measured 11.0
  std::size_t flat = 0;
  for (SimplexIndex s : k.simplices()) flat += t2::is_flat(k, s);
  INFO("flat triangles " << flat << " of " << k.simplex_count());
  CHECK(double(flat) < 0.01 * double(k.simplex_count()));
}

TEST_CASE("maintain repairs inverted triangles by edge exchange", "[runtime][maintain]") {
  Complex k = hex_patch(6);
  CellIndex c = nearest(k, Eigen::Vector2d(4.5, 2.6));
  REQUIRE(!k.on_boundary(c));
  const Eigen::Vector2d dir(1, 0);
  CellIndex p, q;
  REQUIRE(sector(k, c, dir, p, q));
  // Physics pushed c just past the edge pq: its triangle (c, p, q) is inverted.
  Eigen::Vector2d mid = 0.5 * (k.pos2(p) + k.pos2(q));
  k.pos2(c) = mid + 0.05 * (mid - k.pos2(c)).normalized();
  CHECK(!k.validate().empty());
  t2::MaintenanceReport r = t2::maintain(k);
  CHECK(r.inverted_flips >= 1);
  CHECK(r.inverted_left == 0);
  require_valid(k);
}

TEST_CASE("maintain with stop_if_inverted: stops, the complex untouched, only when a triangle is not positive",
          "[runtime][maintain]") {
  auto snapshot = [](const Complex& k) {
    std::vector<double> out;
    for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
      out.push_back(k.simplex_alive(s) ? 1.0 : 0.0);
      if (k.simplex_alive(s))
        for (int j = 0; j < 3; ++j) {
          const CellIndex c = k.simplex(s)[static_cast<std::size_t>(j)];
          out.insert(out.end(), {double(c), k.pos2(c).x(), k.pos2(c).y()});
        }
    }
    return out;
  };
  // A jittered disk with flips to do (Delaunay, flat): without an inverted triangle the flag
  // changes nothing.
  Complex valid = mesh::disk(12, 2000);
  SplitMix64 rng(7);
  for (CellIndex c : valid.cells())
    if (!valid.on_boundary(c)) valid.pos2(c) += Eigen::Vector2d(rng.uniform(-0.08, 0.08), rng.uniform(-0.08, 0.08));
  REQUIRE(valid.validate().empty());
  Complex plain = valid;
  const t2::MaintenanceReport a = t2::maintain(plain);
  const t2::MaintenanceReport b = t2::maintain(valid, nullptr, nullptr, 0, {}, nullptr, nullptr, true, true);
  CHECK(!b.stopped);
  CHECK(a.delaunay_flips + a.flat_flips > 0);
  CHECK(b.delaunay_flips == a.delaunay_flips);
  CHECK(b.flat_flips == a.flat_flips);
  CHECK(snapshot(valid) == snapshot(plain));

  // One triangle turned over: it stops with the complex as it was; without the flag it repairs.
  Complex k = hex_patch(6);
  CellIndex c = nearest(k, Eigen::Vector2d(4.5, 2.6));
  CellIndex p, q;
  REQUIRE(sector(k, c, Eigen::Vector2d(1, 0), p, q));
  const Eigen::Vector2d mid = 0.5 * (k.pos2(p) + k.pos2(q));
  k.pos2(c) = mid + 0.05 * (mid - k.pos2(c)).normalized();
  const std::vector<double> before = snapshot(k);
  const t2::MaintenanceReport stopped = t2::maintain(k, nullptr, nullptr, 0, {}, nullptr, nullptr, true, true);
  CHECK(stopped.stopped);
  CHECK(stopped.inverted_flips + stopped.delaunay_flips + stopped.flat_flips + stopped.valence_flips == 0);
  CHECK(snapshot(k) == before);
  const t2::MaintenanceReport repaired = t2::maintain(k);
  CHECK(!repaired.stopped);
  CHECK(repaired.inverted_flips >= 1);
  require_valid(k);
}

TEST_CASE("maintain: cost of one pass on a 10^5-cell embryo", "[.][bench][maintain]") {
  Complex k = mesh::disk(100, 100000);
  t2::maintain(k);
  for (int round = 0; round < 3; ++round) {
    auto t0 = std::chrono::steady_clock::now();
    t2::MaintenanceReport r;
    for (int rep = 0; rep < 10; ++rep) r = t2::maintain(k);
    t0 += (std::chrono::steady_clock::now() - t0) * 9 / 10;  // one of the ten
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("maintain on %zu cells: %.2f ms (%.1f ns/cell), flips %d\n", k.cell_count(), secs * 1e3,
                secs * 1e9 / double(k.cell_count()), r.delaunay_flips + r.valence_flips + r.flat_flips);
  }
}
