// The organism's boundary surface in 3D (spec §7: frames/step_NNNNNN.ply/.obj and the PNG
// preview): the boundary triangles of the tetrahedral complex, smoothed by Loop subdivision.
//
// Why Loop subdivision (and not an implicit surface of the cells' spheres): it keeps the
// boundary's topology exactly — the output is watertight, manifold and consistently oriented
// whenever the complex's boundary is, its Euler characteristic is the boundary's, and two
// lobes that touch stay two lobes instead of fusing like metaballs; its limit surface is C²
// almost everywhere (C¹ at the few irregular vertices), which reads as soft and organic; and it
// is linear in the output size with no grid to choose (marching cubes at a resolution that
// resolves cells costs ~(extent/cell)³ samples per frame). Loop is approximating, so convex
// parts shrink a little: control points are first pushed out along their normal by
// `inflate`·radius, towards the outer envelope of the boundary cells' spheres.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sds::surface {

// The organism as plain arrays: n cells and positively oriented tetrahedra (the complex's
// invariant; the boundary's orientation is combinatorial, so a tetrahedron physics inverted
// for a moment does not flip its face).
struct TetMesh {
  std::span<const double> x, y, z;
  std::span<const std::array<std::int32_t, 4>> tets;
  std::span<const double> radius;  // n, or empty (no inflation)
  std::span<const double> scalar;  // n, or empty: a per-cell value carried to the surface
};

// A boundary face: its corners in outward order (counter-clockwise seen from outside for a
// positive tetrahedron) and the tetrahedron's fourth corner.
struct BoundaryFace {
  std::array<std::int32_t, 3> corners;
  std::int32_t opposite;
};

// Scratch of the face and edge sorts (reused without allocating once warm).
template <std::size_t N>
struct SortScratch {
  std::vector<std::array<std::int32_t, N>> keys, sorted;
  std::vector<std::uint32_t> offsets;
};

// Every face that belongs to exactly one tetrahedron, ordered by its sorted corners.
// Returns false (and `error` says which) if a face belongs to more than two tetrahedra or a
// tetrahedron repeats a cell.
bool boundary_faces(std::span<const std::array<std::int32_t, 4>> tets, std::vector<BoundaryFace>& faces,
                    SortScratch<4>& scratch, std::string& error);

// A triangle mesh with one optional scalar per vertex.
struct Surface {
  std::vector<double> x, y, z;
  std::vector<double> scalar;  // one per vertex, or empty
  std::vector<std::array<std::int32_t, 3>> triangles;  // outward oriented
  std::size_t vertex_count() const { return x.size(); }
};

struct Options {
  int levels = 2;        // Loop subdivision levels (each multiplies the triangles by 4)
  double inflate = 0.5;  // control points move out by inflate·radius along their normal
};

// Loop subdivision, one level at a time; keeps its scratch arrays between calls.
class Subdivider {
 public:
  // One level of `in` into `out` (scalars too, by the same weights). Edges in other than two
  // triangles are creases (midpoints; crease vertices use the cubic B-spline rule), so a
  // non-manifold input stays as watertight as it was.
  void subdivide(const Surface& in, Surface& out);

 private:
  SortScratch<3> keys_;  // (low, high, half-edge)
  std::vector<std::int32_t> he_edge_, edge_a_, edge_b_, edge_count_, opp0_, opp1_;
  std::vector<std::int32_t> valence_, creases_;
  std::vector<double> sum_, crease_sum_;  // 4 channels per vertex: x, y, z, scalar
};

// Builds the smoothed surface frame after frame, reusing its arrays.
class SurfaceBuilder {
 public:
  // False on an invalid mesh (index out of range, a cell repeated in a tetrahedron, a face in
  // more than two tetrahedra, array sizes); error() says what.
  bool build(const TetMesh& mesh, const Options& options = {});
  const Surface& surface() const { return surface_; }
  // Level-0 vertex i of the surface is cell control_cells()[i] (the boundary cells, ascending).
  const std::vector<std::int32_t>& control_cells() const { return cells_; }
  const std::string& error() const { return error_; }

 private:
  std::vector<BoundaryFace> faces_;
  SortScratch<4> keys_;
  std::vector<std::int32_t> cells_, local_;
  Surface surface_, next_;
  Subdivider subdivider_;
  std::vector<double> nx_, ny_, nz_;
  std::string error_;
};

// Area-weighted vertex normals (unit; zero for an isolated vertex).
void vertex_normals(const Surface& s, std::vector<double>& nx, std::vector<double>& ny, std::vector<double>& nz);

// What the tests and a user check: every edge in exactly two faces (watertight), each way
// once (consistently oriented), V − E + F, and the enclosed volume (positive when outward).
struct Topology {
  std::size_t vertices = 0, edges = 0, faces = 0;
  std::size_t open_edges = 0;          // in one face
  std::size_t nonmanifold_edges = 0;   // in three or more faces
  std::size_t misoriented_edges = 0;   // in two faces that traverse it the same way
  long euler = 0;
  double volume = 0;
  bool watertight() const { return open_edges == 0 && nonmanifold_edges == 0; }
  bool oriented() const { return misoriented_edges == 0; }
};
Topology topology(const Surface& s);

}  // namespace sds::surface
