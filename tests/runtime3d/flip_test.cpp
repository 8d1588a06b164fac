// Bistellar flips 2-3, 3-2, 4-4, 2-2 and edge removal: results valid and positively oriented, inverses of each other,
// and refused when they would duplicate an edge or face or make a bad tetrahedron.
#include "helpers.h"

#include "topology3d/embryo3d.h"
#include "topology3d/topology3d.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <set>

using namespace sds;
using namespace sds::test3d;

namespace {

std::set<std::array<CellIndex, 4>> tet_set(const Complex& k) {
  std::set<std::array<CellIndex, 4>> out;
  for (SimplexIndex s : k.simplices()) {
    std::array<CellIndex, 4> t;
    std::copy(k.simplex(s).begin(), k.simplex(s).end(), t.begin());
    std::sort(t.begin(), t.end());
    out.insert(t);
  }
  return out;
}

}  // namespace

TEST_CASE("2-3 then 3-2 restores the bipyramid", "[runtime3d][flip]") {
  Complex k = bipyramid();
  auto before = tet_set(k);
  REQUIRE(topo3d::flip23(k, 0, 1, 2));
  REQUIRE(k.simplex_count() == 3);
  REQUIRE_VALID(k);
  CHECK(k.adjacent(3, 4));
  CHECK(k.simplices_containing(std::array<CellIndex, 3>{0, 1, 2}.data(), 3).empty());
  REQUIRE(topo3d::flip32(k, 3, 4));
  REQUIRE_VALID(k);
  CHECK(tet_set(k) == before);
  CHECK(!k.adjacent(3, 4));
}

TEST_CASE("flips are refused when they would break an invariant", "[runtime3d][flip]") {
  SECTION("2-3 on a boundary face, 3-2 on a boundary edge") {
    Complex k = bipyramid();
    CHECK(!topo3d::flip23(k, 0, 1, 3));
    CHECK(!topo3d::flip32(k, 0, 1));
    CHECK(k.simplex_count() == 2);
  }
  SECTION("2-3 when the segment between the apexes misses the shared face (non-convex)") {
    Complex k = bipyramid();
    k.pos3(3) = Eigen::Vector3d(3, 0, 0.2);
    k.pos3(4) = Eigen::Vector3d(3, 0, -0.2);
    REQUIRE_VALID(k);
    CHECK(!topo3d::flip23(k, 0, 1, 2));
    CHECK(k.simplex_count() == 2);
    REQUIRE_VALID(k);
  }
  SECTION("3-2 on an edge of four tetrahedra; a degenerate 2-3") {
    Complex k = octahedron_star();
    // Edge (0,5) has four tetrahedra around it, not three: no 3-2.
    CHECK(!topo3d::flip32(k, 0, 5));
    // The face (0,1,2) has apexes 5 and 6, whose segment passes through cell 0, a corner of the
    // face: the new tetrahedra would be flat, so the 2-3 is refused.
    CHECK(!topo3d::flip23(k, 0, 1, 2));
    REQUIRE_VALID(k);
  }
}

TEST_CASE("4-4 on an edge with four tetrahedra", "[runtime3d][flip]") {
  // Edge (5,6) through the centre of a square ring 1..4, with the centre cell removed: build the
  // four tetrahedra around edge (5,6) directly.
  Complex k(3);
  add(k, 0, 0, 0);  // unused slot 0 keeps indices readable; removed below
  add(k, 1, 0, 0), add(k, 0, 1, 0), add(k, -1, 0, 0), add(k, 0, -1, 0);
  add(k, 0, 0, 1), add(k, 0, 0, -1);
  k.remove_cell(0);
  for (int i = 0; i < 4; ++i) add_tet(k, 5, 6, 1 + i, 1 + (i + 1) % 4);
  REQUIRE_VALID(k);
  REQUIRE(topo3d::flip44(k, 5, 6, 1));
  REQUIRE_VALID(k);
  CHECK(!k.adjacent(5, 6));
  CHECK(k.adjacent(1, 3));
  CHECK(k.simplex_count() == 4);
  CHECK(!topo3d::flip44(k, 1, 3, 1));  // 1 is an end of the edge, not on its ring
  REQUIRE(topo3d::flip44(k, 1, 3, 2));  // to the other diagonal
  REQUIRE_VALID(k);
  CHECK(k.adjacent(2, 4));
  REQUIRE(topo3d::flip44(k, 2, 4, 5));  // and back to the original edge
  REQUIRE_VALID(k);
  CHECK(k.adjacent(5, 6));
}

TEST_CASE("flips on an embryo keep it valid; quality maintenance helps", "[runtime3d][flip][quality]") {
  Complex k = mesh3d::sphere(1.0, 400);
  int done = 0;
  for (SimplexIndex s : k.simplices()) {
    if (!k.simplex_alive(s)) continue;
    const Simplex t = k.simplex(s);
    if (topo3d::flip23(k, t[0], t[1], t[2])) {
      ++done;
      std::vector<CellIndex> cells(t.begin(), t.end());
      auto v = k.validate_star(cells.data(), cells.size());
      INFO(joined(v));
      REQUIRE(v.empty());
    }
  }
  CHECK(done > 20);
  REQUIRE_VALID(k);
  topo3d::QualityStats before = topo3d::measure_quality(k);
  topo3d::QualityStats after = topo3d::improve_quality(k);
  REQUIRE_VALID(k);
  INFO("before " << before.min_dihedral_deg << " (" << before.below_threshold << " poor), after "
                 << after.min_dihedral_deg << " (" << after.below_threshold << " poor), flips " << after.flips);
  CHECK(after.flips > 0);
  CHECK(after.below_threshold < before.below_threshold);
  CHECK(after.min_dihedral_deg >= before.min_dihedral_deg);
}

TEST_CASE("repair_inverted removes an inverted tetrahedron by flips", "[runtime3d][flip]") {
  // The bipyramid after 2-3 has three tetrahedra around edge 3-4; pushing cell 0 across the
  // axis inverts one of them, and a 3-2 flip (whose two new tetrahedra are fine) repairs it.
  Complex k = bipyramid();
  REQUIRE(topo3d::flip23(k, 0, 1, 2));
  k.pos3(0) = Eigen::Vector3d(-0.2, 0, 0);
  bool inverted = false;
  for (SimplexIndex s : k.simplices()) inverted |= !(k.signed_volume(s) > 0);
  REQUIRE(inverted);
  CHECK(topo3d::repair_inverted(k) == 0);
  REQUIRE_VALID(k);
}

TEST_CASE("2-2 on a flat boundary, refused where the surface is bent", "[runtime3d][flip]") {
  auto make = [](double lift) {
    Complex k(3);
    add(k, 0, 0, 0);            // a
    add(k, 1, 1, 0);            // b
    add(k, 1, 0, lift);         // x0
    add(k, 0.5, 0.5, 1);        // x1, the apex
    add(k, 0, 1, 0);            // x2
    add_tet(k, 0, 1, 2, 3);
    add_tet(k, 0, 1, 4, 3);
    return k;
  };
  Complex flat = make(0);
  REQUIRE_VALID(flat);
  REQUIRE(topo3d::flip22(flat, 0, 1));
  REQUIRE_VALID(flat);
  CHECK(!flat.adjacent(0, 1));
  CHECK(flat.adjacent(2, 4));
  CHECK(!topo3d::flip22(flat, 3, 2));  // an edge with one tetrahedron: nothing to exchange
  Complex bent = make(0.5);
  REQUIRE_VALID(bent);
  CHECK(!topo3d::flip22(bent, 0, 1));
  CHECK(bent.adjacent(0, 1));
}

TEST_CASE("quality maintenance brings crowded cells down by 3-2 flips", "[runtime3d][quality]") {
  Complex k = mesh3d::sphere(1.5, 1500);
  auto crowded = [&](int limit) {
    int n = 0;
    for (CellIndex c : k.cells()) n += int(k.valence(c)) > limit;
    return n;
  };
  const int limit = 16;
  const int before = crowded(limit);
  REQUIRE(before > 10);
  topo3d::QualityStats q = topo3d::improve_quality(k, {10.0, limit, 4});
  REQUIRE_VALID(k);
  INFO("cells above valence " << limit << ": " << before << " -> " << crowded(limit) << ", flips " << q.flips);
  CHECK(crowded(limit) < before);
  CHECK(q.min_dihedral_deg > 0);
}

namespace {

// The edge a = 0 (0, 0, 1), b = 1 (0, 0, -1) with a ring of m cells around it in the plane z = 0
// (on the unit circle, each lifted by lift(i)): m tetrahedra. half: a half circle, the edge on
// the boundary (m − 1 tetrahedra), the last ring cell at angle end_deg.
Complex edge_star(int m, bool half = false, double end_deg = 180, double (*lift)(int) = nullptr) {
  Complex k(3);
  add(k, 0, 0, 1);
  add(k, 0, 0, -1);
  for (int i = 0; i < m; ++i) {
    const double t = half ? end_deg * M_PI / 180 * i / (m - 1) : 2 * M_PI * i / m;
    add(k, std::cos(t), std::sin(t), lift ? lift(i) : 0.0);
  }
  for (int i = 0; i < (half ? m - 1 : m); ++i) add_tet(k, 0, 1, CellIndex(2 + i), CellIndex(2 + (i + 1) % m));
  return k;
}

double total_volume(const Complex& k) {
  double v = 0;
  for (SimplexIndex s : k.simplices()) v += k.signed_volume(s);
  return v;
}

double worst_dihedral(const Complex& k) {
  double q = M_PI;
  for (SimplexIndex s : k.simplices()) q = std::min(q, topo3d::min_dihedral(k, s));
  return q;
}

}  // namespace

TEST_CASE("edge removal replaces the m tetrahedra around an edge by the best 2(m - 2)", "[runtime3d][flip]") {
  for (int m = 3; m <= topo3d::kMaxEdgeRing; ++m) {
    INFO("ring of " << m);
    Complex k = edge_star(m, false, 180, [](int i) { return 0.05 * ((i * 7) % 3 - 1); });
    REQUIRE_VALID(k);
    const double volume = total_volume(k);
    topo3d::Flip f;
    REQUIRE(topo3d::plan_edge_removal(k, 0, 1, f));
    CHECK(f.n_removed == m);
    CHECK(f.n_added == 2 * (m - 2));
    // No fan (all triangles at one ring cell) has a better worst tetrahedron than the plan.
    double planned = M_PI;
    for (int i = 0; i < f.n_added; ++i) {
      const Simplex& t = f.added[i];
      planned = std::min(planned, topo3d::min_dihedral(k.pos3(t[0]), k.pos3(t[1]), k.pos3(t[2]), k.pos3(t[3])));
    }
    for (int apex = 0; apex < m; ++apex) {
      double fan = M_PI;
      for (int j = 1; j + 1 < m; ++j) {
        const CellIndex x = CellIndex(2 + apex), y = CellIndex(2 + (apex + j) % m), z = CellIndex(2 + (apex + j + 1) % m);
        for (CellIndex tip : {CellIndex(0), CellIndex(1)}) {
          Eigen::Vector3d p[4] = {k.pos3(x), k.pos3(y), k.pos3(z), k.pos3(tip)};
          if ((p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]) < 0) std::swap(p[1], p[2]);
          fan = std::min(fan, topo3d::min_dihedral(p[0], p[1], p[2], p[3]));
        }
      }
      CHECK(planned >= fan - 1e-12);
    }
    topo3d::apply(k, f);
    REQUIRE_VALID(k);
    CHECK(!k.adjacent(0, 1));
    CHECK(k.simplex_count() == std::size_t(2 * (m - 2)));
    CHECK(total_volume(k) == Approx(volume).epsilon(1e-12));  // the same polyhedron
  }
  SECTION("refused on a ring too long, and when no triangulation is well shaped") {
    Complex big = edge_star(topo3d::kMaxEdgeRing + 1);
    topo3d::Flip f;
    CHECK(!topo3d::plan_edge_removal(big, 0, 1, f));
    // The ring folded over a's and b's heights: every ring triangle has a or b on its wrong side.
    Complex folded = edge_star(6, false, 180, [](int i) { return i % 2 ? 2.0 : -2.0; });
    REQUIRE_VALID(folded);
    CHECK(!topo3d::plan_edge_removal(folded, 0, 1, f));
  }
}

TEST_CASE("edge removal on the boundary: where the surface is flat, or anywhere when asked", "[runtime3d][flip]") {
  for (int m = 3; m <= 6; ++m) {
    INFO("ring path of " << m);
    Complex flat = edge_star(m, true, 180);
    REQUIRE_VALID(flat);
    const double volume = total_volume(flat);
    topo3d::Flip f;
    REQUIRE(topo3d::plan_edge_removal(flat, 0, 1, f));
    CHECK(f.n_removed == m - 1);
    CHECK(f.n_added == 2 * (m - 2));
    topo3d::apply(flat, f);
    REQUIRE_VALID(flat);
    CHECK(!flat.adjacent(0, 1));
    CHECK(flat.adjacent(2, CellIndex(2 + m - 1)));
    CHECK(total_volume(flat) == Approx(volume).epsilon(1e-12));
    // Bent 30 degrees: refused by default, done when any bend is allowed.
    Complex bent = edge_star(m, true, 150);
    REQUIRE_VALID(bent);
    CHECK(!topo3d::plan_edge_removal(bent, 0, 1, f));
    REQUIRE(topo3d::plan_edge_removal(bent, 0, 1, f, 180));
    topo3d::apply(bent, f);
    REQUIRE_VALID(bent);
    CHECK(!bent.adjacent(0, 1));
  }
  // A reflex wedge of 355 degrees: its boundary faces are 175 degrees apart, which the first
  // face's inner ring cell alone would judge as 5 (each face is judged by its own tetrahedron).
  Complex reflex = edge_star(4, true, 355);
  REQUIRE_VALID(reflex);
  topo3d::Flip f;
  CHECK(!topo3d::plan_edge_removal(reflex, 0, 1, f));
}

TEST_CASE("a boundary flip that would take in a crease holding another part is refused", "[runtime3d][flip]") {
  // Another part of the organism (a lone tetrahedron) with a corner at `at`.
  auto with_part = [](Complex k, const Eigen::Vector3d& at) {
    const auto first = CellIndex(k.cell_slots());
    add(k, at.x(), at.y(), at.z());
    add(k, at.x() + 2, at.y() - 2, at.z() + 0.5);
    add(k, at.x() + 2, at.y() - 1, at.z() - 0.5);
    add(k, at.x() + 1, at.y() - 2, at.z());
    add_tet(k, first, CellIndex(first + 1), CellIndex(first + 2), CellIndex(first + 3));
    return k;
  };
  topo3d::Flip f;
  // A crease of 270 degrees around ab (tissue from angle 0 to 270): removing ab adds the
  // tetrahedron (a, b, x0, x4) over the notch between 270 and 360 degrees.
  const Complex crease = edge_star(5, true, 270);
  {
    Complex k = with_part(crease, {0.3, -0.3, 0});  // a cell in the notch
    REQUIRE_VALID(k);
    topo3d::Space space(k);
    CHECK(space.occupied({0, 1, 2, 6}));
    CHECK(!topo3d::plan_edge_removal(k, 0, 1, f, 180, &space));
    REQUIRE(topo3d::plan_edge_removal(k, 0, 1, f, 180));  // (without the question it is done)
  }
  {
    Complex k = with_part(crease, {1.5, -1.5, 0});  // the part nearby, outside the notch
    REQUIRE_VALID(k);
    topo3d::Space space(k);
    CHECK(!space.occupied({0, 1, 2, 6}));
    REQUIRE(topo3d::plan_edge_removal(k, 0, 1, f, 180, &space));
    const double before = total_volume(k);
    topo3d::apply(k, f);
    REQUIRE_VALID(k);
    CHECK(total_volume(k) > before);  // a concave bend takes the notch in
  }
  {
    // A convex bend gives its tetrahedron up (the region shrinks): never asked, even with a
    // cell in that tetrahedron.
    Complex k = with_part(edge_star(5, true, 60), {0.5, 0.3, 0});
    REQUIRE_VALID(k);
    topo3d::Space space(k);
    REQUIRE(space.occupied({0, 1, 2, 6}));
    REQUIRE(topo3d::plan_edge_removal(k, 0, 1, f, 180, &space));
  }
  {
    // A neighbour of a corner inside is a local fold, not another part: the ring cell x2 moved
    // into the notch's space does not count.
    Complex k = edge_star(5, true, 270);
    k.pos3(4) = Eigen::Vector3d(0.3, -0.3, 0);
    topo3d::Space moved(k);
    CHECK(!moved.occupied({0, 1, 2, 6}));
  }
  {
    // The 2-2 flip at a concave bend of 5 degrees (within its near-flat limit) adds the sliver
    // (a, b, x0, x2): refused when a cell of another part is in it.
    const Complex shallow = edge_star(3, true, 185);
    Complex k = with_part(shallow, {0, -0.02, 0});
    REQUIRE_VALID(k);
    topo3d::Space space(k);
    CHECK(!topo3d::plan_flip22(k, 0, 1, f, &space));
    CHECK(topo3d::plan_flip22(k, 0, 1, f));
    Complex clear = with_part(shallow, {0, -1, 0});
    topo3d::Space empty(clear);
    CHECK(topo3d::plan_flip22(clear, 0, 1, f, &empty));
  }
}

TEST_CASE("repair_inverted lets a cell pushed out through the surface join it", "[runtime3d][flip]") {
  // The octahedron's centre pushed through its face (1, 2, 5): that tetrahedron turns over, no
  // flip has well-shaped results, and removing it makes the centre a boundary cell.
  Complex k = octahedron_star();
  k.pos3(0) = Eigen::Vector3d(0.4, 0.4, 0.4);
  int inverted = 0;
  for (SimplexIndex s : k.simplices()) inverted += !(k.signed_volume(s) > 0);
  REQUIRE(inverted == 1);
  CHECK(topo3d::repair_inverted(k) == 0);
  REQUIRE_VALID(k);
  CHECK(topo3d::on_boundary(k, 0));
  CHECK(k.simplex_count() == 7);
}

namespace {
// Runs the chunks last to first: a scan must give the lists of running them in order.
struct Backwards final : ChunkRunner {
  void run(std::size_t chunks, const std::function<void(std::size_t)>& body) override {
    for (std::size_t c = chunks; c-- > 0;) body(c);
  }
};
}  // namespace

TEST_CASE("scan_tetrahedra lists the inverted and the poor tetrahedra; improve_quality starts from it",
          "[runtime3d][flip][quality]") {
  // A sphere made worse by 2-3 flips (poor tetrahedra), large enough for several chunks of slots.
  Complex k = mesh3d::sphere(3.0, 12000);
  for (SimplexIndex s = 0; s < k.simplex_slots(); s += 7) {
    if (!k.simplex_alive(s)) continue;
    const Simplex t = k.simplex(s);
    topo3d::flip23(k, t[0], t[1], t[2]);
  }
  REQUIRE_VALID(k);
  REQUIRE(k.simplex_slots() > 2 * kChunkCells);
  const double threshold = 18;
  auto check_scan = [&](const Complex& c, const topo3d::TetScan& scan) {
    // The scan compares normal dots, not angles: a tetrahedron within rounding of the threshold
    // may fall either way. Every one clearly below is listed, none clearly above, in slot order.
    std::vector<SimplexIndex> inverted, below, not_above;
    double worst = 180;
    for (SimplexIndex s = 0; s < c.simplex_slots(); ++s) {
      if (!c.simplex_alive(s)) continue;
      if (!(c.signed_volume(s) > 0)) inverted.push_back(s);
      const double angle = topo3d::min_dihedral(c, s) * 180 / M_PI;
      worst = std::min(worst, angle);
      if (angle < threshold - 1e-9) below.push_back(s);
      if (angle < threshold + 1e-9) not_above.push_back(s);
    }
    CHECK(scan.inverted == inverted);
    CHECK(std::is_sorted(scan.poor.begin(), scan.poor.end()));
    CHECK(std::includes(scan.poor.begin(), scan.poor.end(), below.begin(), below.end()));
    CHECK(std::includes(not_above.begin(), not_above.end(), scan.poor.begin(), scan.poor.end()));
    CHECK(std::abs((M_PI - std::acos(std::clamp(scan.worst, -1.0, 1.0))) * 180 / M_PI - worst) < 1e-6);
    CHECK(scan.min_dihedral_deg == threshold);
  };
  topo3d::TetScan scan, backwards;
  topo3d::scan_tetrahedra(k, threshold, nullptr, scan);
  CHECK(scan.inverted.empty());
  CHECK(scan.poor.size() > 20);
  check_scan(k, scan);
  Backwards runner;
  topo3d::scan_tetrahedra(k, threshold, &runner, backwards);
  CHECK(backwards.poor == scan.poor);
  CHECK(backwards.worst == scan.worst);

  // improve_quality from the scan: the flips of its own scan. From a scan that lists no poor
  // tetrahedron: only the valence flips (the scan is what it reads). From a scan made for
  // another threshold: its own scan again.
  auto improved = [&](const topo3d::TetScan* given, int& flips) {
    Complex c = k;
    topo3d::QualityOptions o;
    o.min_dihedral_deg = threshold;
    o.scan = given;
    flips = topo3d::improve_quality(c, o).flips;
    REQUIRE_VALID(c);
    return tet_set(c);
  };
  int own = 0, from_scan = 0, from_empty = 0, from_other = 0;
  const auto reference = improved(nullptr, own);
  CHECK(own > 20);
  CHECK(improved(&scan, from_scan) == reference);
  CHECK(from_scan == own);
  topo3d::TetScan empty = scan;
  empty.poor.clear();
  CHECK(improved(&empty, from_empty) != reference);
  CHECK(from_empty < own);
  topo3d::TetScan other = empty;
  other.min_dihedral_deg = 25;
  CHECK(improved(&other, from_other) == reference);
  CHECK(from_other == own);

  // Cells pushed through their neighbours: the inverted ones are listed, in slot order.
  Complex pushed = k;
  int moved = 0;
  for (CellIndex c = 0; c < pushed.cell_slots() && moved < 5; c += 997) {
    if (!pushed.alive(c) || pushed.neighbours(c).empty()) continue;
    const CellIndex n = pushed.neighbours(c)[0];
    pushed.pos3(c) = pushed.pos3(c) + 2.5 * (pushed.pos3(n) - pushed.pos3(c));
    ++moved;
  }
  topo3d::TetScan after;
  topo3d::scan_tetrahedra(pushed, threshold, nullptr, after);
  CHECK(after.inverted.size() >= 5);
  CHECK(after.worst == -1);
  check_scan(pushed, after);
}
