// Topological operations on a 2D complex (seed report §4.2): edge flip (movement by edge
// exchange), division (internal, on the boundary along/away), death, and mesh balancing.
#pragma once

#include "complex/complex.h"
#include "sim/parallel.h"

#include <Eigen/Core>

#include <cmath>

namespace sds::topo2d {

// Every operation checks before it mutates and returns false (changing nothing, except where
// noted) when it cannot keep every invariant of spec §6; it never leaves the complex invalid.

// --- edge flip (edge exchange, Figure 24) ---
// Replaces the interior edge ab, shared by triangles (a,b,c) and (b,a,d), by the edge cd.
// Refused for boundary edges, when cd is already an edge (a duplicate edge; this also forbids
// taking a valence-3 interior cell to valence 2), or when a new triangle would not be
// positively oriented (the quadrilateral acbd is not strictly convex).
bool can_flip(const Complex& k, CellIndex a, CellIndex b);
bool flip(Complex& k, CellIndex a, CellIndex b);

// --- division (Figures 21-23) ---
struct Division {
  bool ok = false;
  CellIndex fore = kNone;  // the new cell, placed along +direction (new id)
  CellIndex aft = kNone;   // keeps the mother's slot and id
};

// Daughters get radius r * 2^(-1/2) (half the area each) and sit at c ± delta·dir, with delta
// the largest of a few fractions of the daughter radius (capped by the distance to the
// nearest neighbour) for which every new triangle is positively oriented.

// Internal cell: its link cycle of n faces is split into two arcs. Following Figure 21 the fore
// daughter gets the arc of floor(n/2) consecutive faces centred on the division direction
// (faces f_1..f_floor(n/2) of the breadth-first order from the face f_1 the direction points
// into) and the aft daughter the remaining ones; the split endpoints a, b get the new triangles
// (a, fore, aft) and (fore, b, aft). If no such arc gives a valid geometry, less balanced arcs
// are tried (still centred on the direction).
Division divide_internal(Complex& k, CellIndex c, const Eigen::Vector2d& dir);
// Boundary cell, division along the boundary (Figure 22): both daughters stay on the boundary;
// the link path is split at one neighbour x, as equally as possible, and the new triangle
// (daughter, x, daughter) joins them; the new boundary edge is fore-aft.
Division divide_boundary_along(Complex& k, CellIndex c, const Eigen::Vector2d& dir);
// Boundary cell, division away from the boundary (Figure 23, configuration c1): the fore
// daughter moves inward (dir is turned to point inward) and becomes interior, taking a
// contiguous arc of the link path; the aft daughter stays on the boundary.
Division divide_boundary_away(Complex& k, CellIndex c, const Eigen::Vector2d& dir);
// Dispatch: internal cells divide internally; boundary cells divide along the boundary when
// dir is closer to the boundary tangent than to its normal, otherwise away (each falls back
// to the other kind if it cannot be done).
Division divide(Complex& k, CellIndex c, const Eigen::Vector2d& dir);
// Without a direction: along the direction of least resistance, which we take to be the longest
// principal axis of the cell's neighbourhood (the eigenvector of the largest eigenvalue of
// sum u u^T over the offsets u to its neighbours): the daughters go where the tissue has room,
// and the split cuts the neighbourhood across its long axis, as a short-axis division of a
// stretched cell in a tissue (Hertwig's rule). Sign fixed (x > 0, else y > 0) for determinism.
Eigen::Vector2d least_resistance_direction(const Complex& k, CellIndex c);
Division divide(Complex& k, CellIndex c);

// Outward unit normal of the boundary at a boundary cell (bisector of its exterior angle).
Eigen::Vector2d boundary_normal(const Complex& k, CellIndex c);

// --- death (Figure 26) ---
// Internal cell: successive edge removal — flip the cell's edges (best-shaped valid flip first)
// until its valence is 3, then remove it and merge its three triangles into one (if no edge can
// flip, the dying cell first moves inside its star so that one can). Boundary cell:
// flip away edges to neighbours that are themselves on the boundary (removing the star would
// pinch them), then remove the cell with its triangles; if that cannot be done (a flip is
// degenerate, or an end of its link path would dangle) the cell instead merges into one of its
// two boundary neighbours (an edge collapse along the boundary, under the link condition).
// On failure returns false; flips already done remain (each leaves a valid complex).
bool kill(Complex& k, CellIndex c);

// --- valence bounds ---
// The valence (number of neighbours) every balancing flip respects, and that balance()
// restores where divisions or deaths broke it: Matela and Fletterick's rule that a cell with
// more than nine neighbours rearranges by edge exchange. A boundary cell's bound is one less
// (its link is a path, one neighbour more than its triangles).
struct ValenceBounds {
  int max_interior = 9, min_interior = 4;
  int max_boundary = 8, min_boundary = 2;
};
// Valence and boundary status from the cell's incident triangles (no allocation).
int valence_of(const Complex& k, CellIndex c, bool* boundary = nullptr);

// --- mesh balancing ---
// Valence repair, then Lawson flips toward a Delaunay triangulation: an interior edge is
// flipped when the two angles opposite it sum to more than pi (+ a tolerance) and the flip is
// valid and keeps every cell within the valence bounds. Valence repair: a cell above its
// maximum flips away one of its edges (the valid flip whose new triangles are best shaped and
// that takes no other cell out of bounds), a cell
// below its minimum gains the neighbour across an opposite edge the same way. Terminates (each
// Delaunay flip lowers the lifted-paraboloid volume; each repair flip lowers the total
// violation, which Delaunay flips never raise). Repair takes the best-shaped valid flip even if
// it makes a thin triangle (physics restores shapes; nothing else restores valence). Returns
// the number of flips; at most
// max_passes worklist rounds.
int balance(Complex& k, int max_passes = 50, const ValenceBounds& bounds = {});

// --- movement by edge exchange (Figure 24) ---
// A cell c moving along `dir` (its active `move` force) pushes between the two neighbours p, q
// of the triangle (c, p, q) that dir points into: the edge pq is exchanged for c-d (d across
// pq), so c gains d as a neighbour and p, q stop touching. This happens when the quadrilateral
// c p d q is nearly non-Delaunay in the direction of motion: angle(p c q) + angle(q d p) >
// pi - slack (a static mesh flips at > pi), the flip is valid (positive triangles, c-d not
// already an edge, pq interior) and keeps the valence bounds. Balancing uses the same slack
// as hysteresis on the edges of moving cells (`moving`), so it does not flip the edge back
// while c keeps moving. Returns whether a flip was made.
inline constexpr double kMoveSlack = 15.0 * M_PI / 180.0;
bool move_flip(Complex& k, CellIndex c, const Eigen::Vector2d& dir, double slack = kMoveSlack,
               const ValenceBounds& bounds = {});

// --- flattened triangles ---
// A triangle is flat when its smallest angle is under kFlatAngle. flip_flat() exchanges one of
// its interior edges — the longest first (a cap, flattened across it), else a shorter one (a
// needle: two close cells stop sharing an edge) — choosing the valid flip within the valence
// bounds that raises the smallest angle of the two triangles involved the most. Returns whether
// a flip was made (none when no flip improves it, e.g. a flat triangle on the boundary).
inline constexpr double kFlatAngle = 10.0 * M_PI / 180.0;
bool is_flat(const Complex& k, SimplexIndex s);
bool flip_flat(Complex& k, SimplexIndex s, const ValenceBounds& bounds = {});

// --- inverted triangles ---
// Each triangle that is not positively oriented (physics turned it over) gets the valid flip of
// one of its edges whose new triangles are best shaped (movement by edge exchange), valence
// bounds notwithstanding, for up to three rounds. Returns the flips made; some inverted
// triangles may remain (the caller then restores positions).
int repair_inverted(Complex& k);

// --- local folds of the boundary ---
// A boundary cell is folded when its triangles turn through more than 2pi around it: an inner
// corner pressed shut (the arms of a U pushed together), where the first and last triangles
// of its star overlap and the boundary edges next to it cross. The collision response leaves
// such folds alone (they are between adjacent cells); mesh maintenance repairs them.
bool is_folded(const Complex& k, CellIndex c);
// Moves a folded cell (with a positively oriented star) by the shortest of a few candidate
// displacements after which its star, closed by the triangle (c, last, first) of its link path,
// is well shaped: its boundary then turns through less than 2pi and the fold is gone. No
// topological change (the cell stays on the boundary, the gap at the corner stays open).
// Returns whether it moved; false (nothing changed) when it is not folded or no candidate works.
bool unfold(Complex& k, CellIndex c);
// Local folds: pairs of boundary edges with no common cell, an endpoint of one adjacent to an
// endpoint of the other, that properly cross (the collision response tests only non-adjacent
// pairs). Each pair counted once.
std::size_t local_fold_crossings(const Complex& k);

// --- mesh maintenance (the step's last stage) ---
struct MaintenanceReport {
  int inverted_flips = 0, move_flips = 0, flat_flips = 0, valence_flips = 0, delaunay_flips = 0;
  std::size_t inverted_left = 0;  // inverted triangles flips could not repair
  int fold_moves = 0;             // folded boundary cells moved by unfold()
  std::size_t folds_left = 0;     // local fold crossings left at the end (local_fold_crossings)
  bool stopped = false;           // stop_if_inverted, and a triangle was not positive: nothing done
};
// In order: (1) inverted triangles (physics turned them over) get the valid flip of one of
// their edges whose triangles are best shaped, valence bounds notwithstanding (validity comes
// first), up to three rounds; (1b) folded boundary cells are unfolded (unfold(), moves only;
// the boundary cells are found in the same pass over the triangles); (2) cells with a non-zero
// active force (move_x/move_y per cell slot; empty spans = no moving cell) make at most one
// move_flip each, in slot order;
// (3) flat triangles get flip_flat; (4) balance(): valence repair and Delaunay flips, with
// kMoveSlack hysteresis on edges of moving cells; finally the local fold crossings left are
// counted (folds_left). Deterministic; cost is one pass over the triangles and one over the
// cell slots, plus work proportional to the boundary and to the flips.
// The scans over every cell and triangle run in fixed chunks on `runner` when there is one
// (the same result for any thread count). `boundary_cells` (optional): the complex's boundary
// cells in increasing slot order, when the caller knows them (flips never change which cells
// are on the boundary; divisions and deaths do) — it saves the pass over every cell's star
// that finds them; the result is the same. `count_folds` false leaves folds_left at 0 (the
// count is a diagnostic: a serial pass over the boundary). `stop_if_inverted`: when some
// triangle's signed area (Complex::signed_volume) is not positive, return after the pass over
// the triangles with `stopped` set and the complex as it was — for a caller that repairs those
// itself first (then calls again): the pass is then also its check for inverted triangles.
MaintenanceReport maintain(Complex& k, const double* move_x = nullptr, const double* move_y = nullptr,
                           std::size_t move_slots = 0, const ValenceBounds& bounds = {},
                           ChunkRunner* runner = nullptr, const std::vector<CellIndex>* boundary_cells = nullptr,
                           bool count_folds = true, bool stop_if_inverted = false);

// Geometric tolerance used by every operation: a new triangle must have area at least
// kMinRelativeArea times its longest edge squared.
inline constexpr double kMinRelativeArea = 1e-9;
bool well_shaped(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

}  // namespace sds::topo2d
