// Local folds of the 2D boundary (issue 4): an inner corner pressed shut turns through more than
// 2pi, its first and last triangles overlap and neighbouring boundary edges cross; mesh
// maintenance detects that and unfolds it.
#include "helpers.h"

#include "mesh/embryo.h"
#include "topology/topology2d.h"

using namespace sds;
using namespace sds::test;

namespace {

// The inner corner of a U whose arms were pushed together: cell 0 at the origin with a fan of
// `n` triangles turning through `degrees` (more than 360: the star overlaps itself), ring cells
// 1..n+1 counter-clockwise, the last one further out than the first (the arm's inner side lies
// over the base's), and a second row of cells around the first ring (the rest of the tissue).
Complex pressed_corner(double degrees, int n = 8) {
  Complex k(2);
  k.add_cell(Eigen::Vector2d(0, 0), 0.5);
  const double step = degrees / n * M_PI / 180;
  for (int i = 0; i <= n; ++i) {
    const double r = 1.0 + 0.4 * i / n;
    k.add_cell(Eigen::Vector2d(r * std::cos(i * step), r * std::sin(i * step)), 0.5);
  }
  for (int i = 1; i <= n; ++i) k.add_triangle(0, CellIndex(i), CellIndex(i + 1));
  // Outer row: cells between consecutive ring cells, further out, each with two triangles.
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector2d mid = 0.5 * (k.pos2(CellIndex(i)) + k.pos2(CellIndex(i + 1)));
    const CellIndex o = k.add_cell(Eigen::Vector2d(1.6 * mid), 0.5);
    k.add_triangle(CellIndex(i + 1), CellIndex(i), o);
  }
  return k;
}

}  // namespace

TEST_CASE("fold: a pressed inner corner is detected and unfolded by maintenance", "[runtime][maintain][fold]") {
  for (double degrees : {362.0, 366.0, 372.0}) {
    INFO("corner turning " << degrees << " degrees");
    Complex k = pressed_corner(degrees);
    require_valid(k);  // combinatorially fine and positively oriented: only the geometry folds
    REQUIRE(k.on_boundary(0));
    REQUIRE(topo2d::is_folded(k, 0));
    const std::size_t before = topo2d::local_fold_crossings(k);
    REQUIRE(before > 0);
    const topo2d::MaintenanceReport r = topo2d::maintain(k);
    CHECK(r.fold_moves == 1);
    CHECK(r.folds_left == 0);
    require_valid(k);
    CHECK(topo2d::local_fold_crossings(k) == 0);
    CHECK_FALSE(topo2d::is_folded(k, 0));
    CHECK(k.on_boundary(0));  // no fusion: the corner stays open
  }
}

TEST_CASE("fold: unfold moves the corner cell just across the line between its boundary neighbours",
          "[runtime][maintain][fold]") {
  Complex k = pressed_corner(370);
  const Eigen::Vector2d before = k.pos2(0);
  REQUIRE(topo2d::unfold(k, 0));
  require_valid(k);
  CHECK_FALSE(topo2d::is_folded(k, 0));
  CHECK(topo2d::local_fold_crossings(k) == 0);
  // The least move: just across the line from the last to the first cell of its link (the
  // kernel's closest point, 5% of the way to the kernel's centre), not to some far point.
  const Eigen::Vector2d first = k.pos2(1), last = k.pos2(9), d = first - last;
  const double behind = -(d.x() * (before - last).y() - d.y() * (before - last).x()) / d.norm();
  REQUIRE(behind > 0);
  CHECK((k.pos2(0) - before).norm() > behind);
  CHECK((k.pos2(0) - before).norm() < behind + 0.1);
  // Nothing else moved; a second call has nothing to do.
  CHECK_FALSE(topo2d::unfold(k, 0));
}

TEST_CASE("fold: no fold, no move (corners up to 2pi, interior cells, a jittered disk)", "[runtime][maintain][fold]") {
  Complex corner = pressed_corner(350);
  CHECK_FALSE(topo2d::is_folded(corner, 0));
  CHECK_FALSE(topo2d::unfold(corner, 0));
  CHECK(topo2d::local_fold_crossings(corner) == 0);
  Complex disk = mesh::disk_embryo(10, 1.0, 0.3, 7);
  const auto cells = disk.cells();
  std::vector<double> x;
  for (CellIndex c : cells) x.push_back(disk.pos2(c).x());
  const topo2d::MaintenanceReport r = topo2d::maintain(disk);
  CHECK(r.fold_moves == 0);
  CHECK(r.folds_left == 0);
  for (std::size_t i = 0; i < cells.size(); ++i) CHECK(disk.pos2(cells[i]).x() == x[i]);  // flips move nothing
  require_valid(disk);
}
