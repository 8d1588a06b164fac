// Topological operations on a 3D (tetrahedral) complex, the generalisation of topology2d.h
// (issue 5): bistellar flips, division (internal, along and away from the boundary), movement
// by flips, death (flips down to four neighbours, then a 4-1 removal; edge collapse fallback),
// repair of inverted tetrahedra and flip-based quality maintenance.
#pragma once

#include "complex/complex.h"
#include "sim/parallel.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace sds::topo3d {

// Every operation checks before it mutates and returns false (changing nothing, except where
// noted) when it cannot keep every invariant of spec §6; it never leaves the complex invalid.
// Operations use thread-local scratch buffers: no heap allocation per operation once warm.

// --- geometry ---
// A new tetrahedron must have signed volume above kMinRelativeVolume times its longest edge cubed.
inline constexpr double kMinRelativeVolume = 1e-7;
bool well_shaped(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& d);
// The smallest of the six dihedral angles (radians) of the tetrahedron; 0 when degenerate.
double min_dihedral(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d);
double min_dihedral(const Complex& k, SimplexIndex s);

// --- space ---
// The live cells' positions in a uniform grid, for the question a flip that enlarges the tissue
// must ask: does the space it takes in hold a cell (of another part of the organism, across a
// crease)? Built on the first query from the positions then, so it stays right while no cell
// moves, appears or dies (the flip passes that consult it change only tetrahedra).
class Space {
 public:
  explicit Space(const Complex& k) : k_(&k) {}
  // Whether a live cell of another part lies strictly inside tetrahedron t (either orientation;
  // a flat t holds nothing): one that is neither a corner of t nor adjacent to one, as the
  // collision detector counts penetration (a neighbour inside is a local fold).
  bool occupied(const Simplex& t);

 private:
  void build();
  std::int64_t index(int axis, double v) const;  // v's grid cell along axis, clamped to the grid
  const Complex* k_;
  bool built_ = false;
  double h_ = 1;                      // grid spacing
  Eigen::Vector3d lo_{0, 0, 0};       // the grid's corner
  std::array<std::int64_t, 3> dims_{};  // grid cells per axis
  std::vector<std::int32_t> start_;     // CSR over grid cells (x fastest) of `cells_`
  std::vector<CellIndex> cells_;
};

// --- bistellar flips ---
// The largest ring an edge removal takes (plan_edge_removal): it removes that many tetrahedra
// and adds up to 2 (ring − 2).
inline constexpr int kMaxEdgeRing = 10;
// A planned flip: the tetrahedra it removes and the ones it adds (positively oriented).
struct Flip {
  std::array<SimplexIndex, kMaxEdgeRing> removed{};
  std::array<Simplex, 2 * (kMaxEdgeRing - 2)> added{};
  int n_removed = 0, n_added = 0;
};
// 2-3: the interior face (a,b,c), shared by tetrahedra with apexes d and e, becomes the three
// tetrahedra around the new edge de. Refused on a boundary face, when de is already an edge, or
// when a new tetrahedron is not well shaped (segment de misses the triangle abc).
bool plan_flip23(const Complex& k, CellIndex a, CellIndex b, CellIndex c, Flip& out);
// 3-2: the interior edge ab with exactly three tetrahedra around it (ring x,y,z) becomes the two
// tetrahedra on the new face xyz. Refused when xyz is already a face or a result is not well shaped.
bool plan_flip32(const Complex& k, CellIndex a, CellIndex b, Flip& out);
// 4-4: the interior edge ab with exactly four tetrahedra around it (ring x0..x3, x = x0 or x2 ...)
// is replaced by the diagonal from x to the ring vertex opposite it. Refused when that diagonal
// is already an edge or a result is not well shaped.
bool plan_flip44(const Complex& k, CellIndex a, CellIndex b, CellIndex x, Flip& out);
// 2-2 on the boundary: the boundary edge ab with exactly two tetrahedra around it (ring x0, x1,
// x2; boundary faces (a,b,x0) and (a,b,x2)) is replaced by the edge x0x2 when the two boundary
// faces are nearly coplanar (outward normals within kMaxBoundaryFlipDeg), so the surface keeps
// its shape. Refused when x0x2 is already an edge or a result is not well shaped.
inline constexpr double kMaxBoundaryFlipDeg = 10.0;
// With `space`, also refused where the surface is concave at ab: the region then gains the
// tetrahedron (a, b, x0, x2) outside the tissue, and a cell in it (a part pressed into a
// crease) would end up inside the tissue.
bool plan_flip22(const Complex& k, CellIndex a, CellIndex b, Flip& out, Space* space = nullptr);
// Edge removal (Shewchuk 2002, "Two discrete optimization algorithms for the topological
// improvement of tetrahedral meshes"): the interior edge ab with a ring x0..x(m-1) of m tetrahedra
// (3 <= m <= kMaxEdgeRing) is replaced by a triangulation T of the ring polygon, each triangle t
// of T giving the tetrahedra (t, a) and (t, b): m tetrahedra become 2(m − 2), the 3-2 and 4-4
// flips being m = 3 and 4. Of the triangulations whose new tetrahedra are all well shaped and
// whose diagonals are not already edges, the one whose worst tetrahedron has the largest
// smallest dihedral angle (Klincsek's dynamic programme over the polygon, O(m³)). Refused when
// there is none.
// A boundary edge ab (its ring a path x0..x(m-1), m − 1 tetrahedra) is removed the same way,
// the polygon closed by the new edge x0 x(m-1); the boundary faces (a, b, x0) and (a, b, x(m-1))
// become (a, x0, x(m-1)) and (b, x0, x(m-1)), so only when their outward normals are within
// max_boundary_deg (the 2-2 flip is m = 3). The region gains (at a concave bend) or loses (at a
// convex one) the tetrahedron (a, b, x0, x(m-1)); with `space`, a gain is refused when that
// tetrahedron holds a cell.
bool plan_edge_removal(const Complex& k, CellIndex a, CellIndex b, Flip& out, double max_boundary_deg = kMaxBoundaryFlipDeg,
                       Space* space = nullptr);
void apply(Complex& k, const Flip& f);
bool flip23(Complex& k, CellIndex a, CellIndex b, CellIndex c);
bool flip32(Complex& k, CellIndex a, CellIndex b);
bool flip44(Complex& k, CellIndex a, CellIndex b, CellIndex x);
bool flip22(Complex& k, CellIndex a, CellIndex b);

// The tetrahedra around edge ab in order: ring[i] -> ring[i+1] with (a,b,ring[i],ring[i+1]) an
// even permutation of tets[i]. closed: an interior edge (a cycle); else a path (boundary edge,
// ring has tets.size() + 1 cells). False if ab is not an edge or the ring is not a cycle/path.
bool edge_ring(const Complex& k, CellIndex a, CellIndex b, std::vector<CellIndex>& ring,
               std::vector<SimplexIndex>& tets, bool& closed);

// --- division ---
struct Division {
  bool ok = false;
  CellIndex fore = kNone;  // the new cell, placed along +direction (new id)
  CellIndex aft = kNone;   // keeps the mother's slot and id
};
// The star of the mother is split: a set F of her link triangles, grown greedily from the one
// the direction points at (always adding the frontier triangle whose centre lies furthest along
// the direction, keeping F a disk), goes to the fore daughter, the rest to the aft daughter, and
// each edge (u,v) of the interface between them becomes the tetrahedron (fore, v, u, aft). F's
// size is |link|/2 when its daughters can sit at least 0.35 of their rest distance apart, else
// the nearest size that allows it (ties: the smaller F), else, within a quarter of the link of
// balance, the size that separates them most. Daughters get radius r·2^(-1/3) (half the volume
// each) and sit on a line through c, fore at c + a·axis and aft at c − b·axis: the axis is dir
// when every interface edge winds around it, else the nearest axis that they all wind around
// (within ~72 degrees of dir); a and b, each up to the daughter radius (the daughters' rest
// distance when both reach it), are half the most that the fore's (the aft's) tetrahedra allow.
// Internal cell: the link is a sphere and the interface a cycle around the direction.
Division divide_internal(Complex& k, CellIndex c, const Eigen::Vector3d& dir);
// Boundary cell, along the boundary: dir is projected on the tangent plane; the link disk is cut
// by a path between two boundary vertices; both daughters stay on the boundary.
Division divide_boundary_along(Complex& k, CellIndex c, const Eigen::Vector3d& dir);
// Boundary cell, away from it: dir is turned inward; F's edges on the link's boundary join the
// interface (their boundary faces pass to the aft daughter), so the interface is a cycle
// around the fore daughter, which becomes interior; the aft stays on the boundary.
Division divide_boundary_away(Complex& k, CellIndex c, const Eigen::Vector3d& dir);
// Dispatch as in 2D: internal cells divide internally; boundary cells away from the boundary
// when |dir·normal| > |dir projected on the tangent plane|, else along (each falls back to the
// other). A cell with a small star (at most six tetrahedra) that cannot divide first gains a
// tetrahedron by a 2-3 flip of a face opposite it, undone (by the 3-2 flip) if the division
// still fails; should the undo be refused (an original tetrahedron was not well shaped), the
// valid flipped star stays.
Division divide(Complex& k, CellIndex c, const Eigen::Vector3d& dir);
// Least resistance, as in 2D: the longest principal axis of the cell's neighbourhood (the
// eigenvector of the largest eigenvalue of sum u u^T over the offsets u to its neighbours);
// sign fixed (first non-zero component positive) for determinism.
Eigen::Vector3d least_resistance_direction(const Complex& k, CellIndex c);
Division divide(Complex& k, CellIndex c);
// Outward unit normal at a boundary cell (area-weighted normals of its boundary faces); zero
// for an interior cell.
Eigen::Vector3d boundary_normal(const Complex& k, CellIndex c);
bool on_boundary(const Complex& k, CellIndex c);

// --- movement (the genome's `move`, and repair after physics) ---
// Moves c by up to `distance` along dir. When the full move would flatten or invert a
// tetrahedron of its star, that tetrahedron is first flipped away across its face opposite c
// (2-3, else 3-2 on an edge of the face: c exchanges neighbours, gaining the cell beyond), up
// to six times, then the distance is halved a few times. Returns the distance actually moved
// (0 if none; flips already done remain, each leaving a valid complex).
double move(Complex& k, CellIndex c, const Eigen::Vector3d& dir, double distance);
// Removes flattened or inverted tetrahedra (signed volume not well shaped) by flips whose new
// tetrahedra are well shaped (3-2 on their edges, 2-3 on their faces, 4-4, edge removal); on the
// surface, failing those, by an edge removal of one of their boundary edges whatever the bend
// there, else by removing the tetrahedron itself when one or two of its faces are on the
// boundary, each new boundary face faces outward and, with one boundary face, the cell opposite
// it has been pushed out through it (it joins the surface). Returns the number of such
// tetrahedra left (the caller then restores positions, as the 2D mesh stage does).
// The scans of every tetrahedron run in fixed chunks on `runner` (the same flips for any count).
int repair_inverted(Complex& k, int max_passes = 3, ChunkRunner* runner = nullptr);

// --- death (the seed's Figure 27) ---
// Internal cell: flips (3-2 on its edges with three tetrahedra around them, else 2-3 on faces
// around its edge with the fewest) until it has four neighbours, then its four tetrahedra are
// replaced by the one of its neighbours (a 4-1 flip); fallback: edge collapse into a neighbour
// (nearest first) under the link condition (checked on the result: every touched link stays a
// sphere or disk) with every resulting tetrahedron well shaped. Boundary cell: edge collapse
// into a boundary neighbour (then any neighbour), which keeps the organism's volume; fallback:
// removing its star outright when every neighbour's link stays a disk. On failure returns
// false; flips already done remain (each leaves a valid complex).
bool kill(Complex& k, CellIndex c);

// --- quality maintenance ---
// One scan of every tetrahedron: those not positively oriented (signed_volume not > 0, the spec's
// §6 orientation) and those whose smallest dihedral angle is below min_dihedral_deg, each in slot
// order, and the smallest face-normal dot of all (see improve_quality). In fixed chunks of slots
// on `runner` (nullptr: inline): the same lists for any thread count.
struct TetScan {
  std::vector<SimplexIndex> inverted, poor;
  double worst = 1;               // the smallest normal dot (-1: an inverted or degenerate one)
  double min_dihedral_deg = 0;    // the threshold `poor` is for
};
void scan_tetrahedra(const Complex& k, double min_dihedral_deg, ChunkRunner* runner, TetScan& out);

struct QualityOptions {
  double min_dihedral_deg = 18.0;  // tetrahedra below this are improved by flips
  int max_valence = 24;            // cells above this lose edges by 3-2 flips that keep quality
  int max_passes = 4;
  // Threads for the scan of every tetrahedron (fixed chunks: the same flips for any count).
  ChunkRunner* runner = nullptr;
  // false: skip the closing summary (another scan of every tetrahedron and cell); the returned
  // below_threshold and min_dihedral_deg are then those before the flips, max_valence 0.
  bool summary = true;
  // Above 0: afterwards, the corners of tetrahedra still below this smallest dihedral angle that
  // the flips could not improve are smoothed (smooth_cell, boundary cells along the surface).
  double smooth_below_deg = 0;
  bool smooth_boundary = false;
  // The scan of k as it is now, for this min_dihedral_deg (scan_tetrahedra): improve_quality
  // starts from its poor tetrahedra instead of scanning again (the same flips). Ignored when its
  // threshold differs.
  const TetScan* scan = nullptr;
};
struct QualityStats {
  int flips = 0;
  int passes = 0;
  int below_threshold = 0;  // tetrahedra still below min_dihedral_deg afterwards
  double min_dihedral_deg = 0;
  int max_valence = 0;
  int smoothed = 0;  // cells moved by smooth_below_deg
};
// Deterministic sweeps in slot order: of the flips (2-3, 3-2, 4-4, and 2-2 on flat boundary)
// that remove a poor tetrahedron, the one that most raises the smallest dihedral angle among the
// tetrahedra it replaces is done, and (first pass) 3-2 flips on crowded cells. The scans compare
// face-normal dot products (no trigonometry); later passes look only at the poor tetrahedra the
// previous pass created. The returned max_valence is estimated from
// tetrahedron counts (tets/2 + 2: exact for interior cells); measure_quality() is exact.
QualityStats improve_quality(Complex& k, const QualityOptions& o = {});
// Moves each interior cell towards the centre of its neighbours (all the way, else half way)
// when that raises the smallest dihedral angle of its star: removes slivers flips cannot.
// Returns the cells moved.
int smooth(Complex& k, int iterations = 1);
// One cell of smooth(): true if it moved. With `boundary`, a boundary cell too, towards the
// centre of its boundary neighbours projected on its tangent plane.
bool smooth_cell(Complex& k, CellIndex c, bool boundary = false);
// Quality summary without changing anything.
QualityStats measure_quality(const Complex& k, double threshold_deg = 18.0);

}  // namespace sds::topo3d
