// Collision detection and response in 3D (spec §5 step 5): a cell inside a tetrahedron of
// another part of the organism is pushed back out. Plain arrays in, no Complex.
//
// Detection is Teschner et al. 2003 ("Optimized spatial hashing for collision detection of
// deformable objects"): every cell is hashed into its integer grid cell (size ~ the average
// edge length), hash(i, j, k) = (i·73856093 xor j·19349663 xor k·83492791) reduced to the
// table, and every tetrahedron looks up the grid cells its bounding box covers; a cell found
// there that lies inside the tetrahedron and is not adjacent to it is a penetrating cell. When
// the organism's bounding box holds few enough grid cells (the usual case) the table is the
// dense grid itself: no hash collisions to reject and a grid row's cells in consecutive
// buckets, ~1.5× faster; the hash keeps memory O(cells) for a sprawling organism.
//
// Response is Heidelberger et al. 2004 ("Consistent penetration depth estimation for
// deformable collision response"): for a penetrating cell with an edge to a cell outside,
// the edge is intersected with the boundary surface; the depth is the distance-weighted mean
// of (x_i − p)·n_i over those intersection points x_i with surface normals n_i, the
// direction the weighted mean of the n_i. Deeper cells (no such edge) get depth and
// direction propagated from already-known neighbours, breadth first. A cell reached by
// neither (a part entirely inside another) is sent to its closest non-adjacent boundary
// triangle. The push-back is shared with the penetrated tetrahedron's corners by barycentric
// weight and inverse mass, so Σ m·x and Σ m·v are unchanged.
//
// Everything (table, connectivity, scratch) lives in the Detector3 and is reused: a warm
// detector does not allocate unless the organism grew.
#pragma once

#include "sim/parallel.h"
#include "surface/surface.h"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace sds::collision {

// The Teschner hash of grid cell (i, j, k) in 32-bit unsigned arithmetic (products wrap),
// brought into [0, table_size) without a division (~25 cycles, and this runs for every grid
// cell of every tetrahedron's bounding box): a Fibonacci multiply spreads the bits, then
// Lemire's multiply-shift scales to the table. Buckets fill as evenly as with the modulo.
inline std::size_t hash_cell3(std::int32_t i, std::int32_t j, std::int32_t k, std::size_t table_size) {
  const std::uint32_t h = (static_cast<std::uint32_t>(i) * 73856093u) ^ (static_cast<std::uint32_t>(j) * 19349663u) ^
                          (static_cast<std::uint32_t>(k) * 83492791u);
  const std::uint32_t mixed = h * 2654435769u;
  return static_cast<std::size_t>((static_cast<std::uint64_t>(mixed) * table_size) >> 32);
}

// The organism as plain arrays: n cells, tetrahedra in either orientation (positive is the
// complex's invariant, but physics can invert one for a moment).
struct Mesh3 {
  std::span<const double> x, y, z;
  std::span<const std::array<std::int32_t, 4>> tets;
  // The cells tested against the tetrahedra: n flags (nonzero: tested), or empty for every
  // cell (Teschner et al.). The step may pass its boundary flags: an interior cell can only
  // enter another part after boundary cells did (found and pushed back) or through a local
  // fold (the mesh stage's business), and testing ~6 n^(2/3) instead of n cells is several
  // times faster on large organisms. The response still moves interior cells (tetrahedron
  // corners) and reads every cell's position.
  std::span<const std::uint8_t> tested = {};
  // The cells' neighbours (the other corners of their tetrahedra) as a CSR: n + 1 offsets and
  // sorted lists, when the caller has them (the step's adjacency); empty: built from `tets`
  // on the first geometric hit. Must describe `tets` exactly.
  std::span<const std::int32_t> nbr_offset = {}, nbr_list = {};
  // The caller's version of `tets`: when nonzero and equal to the previous call's (same
  // detector), the boundary faces found then are reused (their orientation and hashing are
  // always redone from the positions). 0: found anew every call.
  std::uint64_t topology = 0;
};

// Which tetrahedra a cell v is never tested against.
enum class Adjacency {
  incident,  // the tetrahedra that have v as a corner
  one_ring,  // also those with a corner that is an edge-neighbour of v (local folds are the
             // mesh stage's business, as in 2D); the default
};

struct Params3 {
  Adjacency adjacency = Adjacency::one_ring;
  // Grid cell size = cell_factor · (root-mean-square edge length of the tetrahedra); Teschner
  // et al. find the average edge length a good choice (the RMS is within a few per cent of it
  // on reasonable meshes and needs no square root per edge).
  double cell_factor = 1;
  // A penetrating cell is pushed this far beyond its estimated depth (a small margin keeps
  // it from landing exactly on the face and being found again).
  double margin = 1e-2;  // in units of the grid cell size
  // The cells' grid is dense (one bucket per grid cell of the bounding box) when the box holds
  // at most dense_grid_limit · cells + 4096 grid cells, else the Teschner hash table of ~2 ×
  // cells buckets. Both find the same contacts; 0 always hashes.
  double dense_grid_limit = 8;
};

// One penetrating cell: `vertex` inside tetrahedron `tet` (of those that contain it, the
// first by sorted corners) with barycentric coordinates `weights` of its corners. Moving the vertex by
// depth·(nx, ny, nz) relative to the tetrahedron resolves the penetration: depth is the
// Heidelberger estimate, at least the distance along the direction to leave the penetrated
// tetrahedron, plus the margin.
struct Contact3 {
  std::int32_t vertex = -1;
  std::int32_t tet = -1;
  std::array<std::int32_t, 4> corners{-1, -1, -1, -1};  // the tetrahedron's cells
  std::array<double, 4> weights{};                       // barycentric, of the corners
  double nx = 0, ny = 0, nz = 0;  // unit direction out of the penetrated part
  double depth = 0;
  // How depth and direction were found: 0 the cell's own edges crossed the surface,
  // k > 0 propagated over k edges, -1 the closest boundary triangle (nothing to propagate from).
  int hops = 0;
  friend bool operator==(const Contact3&, const Contact3&) = default;
};

struct Stats3 {
  std::size_t cells = 0, tets = 0, boundary_triangles = 0;
  std::size_t table_size = 0;
  double cell_size = 0;
  std::size_t candidate_tests = 0;  // point-in-tetrahedron tests done
  std::size_t penetrating = 0;
  std::size_t closest_triangle_fallbacks = 0;
  bool dense = false;         // the dense grid was used instead of the hash table
  bool invalid_mesh = false;  // a face in three or more tetrahedra: no surface, no contacts
};

class Detector3 {
 public:
  // Threads for the tetrahedra of find_penetrations, in fixed chunks (nullptr: inline); the
  // contacts are the same for any thread count.
  ChunkRunner* runner = nullptr;

  // Finds every penetrating cell; contacts sorted by vertex, independent of the order of the
  // tetrahedra (and of their corners, to rounding) and of the hash's iteration order.
  const std::vector<Contact3>& detect(const Mesh3& mesh, const Params3& params = {});
  // Only the detection part (Teschner): for each cell the non-adjacent tetrahedron
  // containing it (of several, the first by sorted corners), or -1. Valid after detect() / find_penetrations().
  const std::vector<std::int32_t>& find_penetrations(const Mesh3& mesh, const Params3& params = {});
  const std::vector<std::int32_t>& penetrated() const { return inside_tet_; }
  const std::vector<Contact3>& contacts() const { return contacts_; }
  const Stats3& stats() const { return stats_; }

 private:
  void build_connectivity(const Mesh3& mesh);
  void build_hash(const Mesh3& mesh, const Params3& params);
  void build_boundary(const Mesh3& mesh);
  bool adjacent(std::int32_t v, const std::array<std::int32_t, 4>& t, Adjacency adjacency) const;
  bool adjacent_triangle(std::int32_t v, const std::array<std::int32_t, 3>& f) const;
  void estimate_depths(const Mesh3& mesh, const Params3& params);
  // The first non-adjacent boundary triangle segment pq crosses (parameter s), or -1;
  // exits_only: only triangles crossed from inside to outside.
  std::int32_t first_crossing(const Mesh3& mesh, std::int32_t v, const std::array<double, 3>& p,
                              const std::array<double, 3>& q, bool exits_only, double& s) const;
  std::int32_t floor_cell(double c) const {  // floor(c / h) without libm
    const double q = c * inv_h_;
    const std::int32_t f = static_cast<std::int32_t>(q);
    return f - (static_cast<double>(f) > q);
  }
  void closest_boundary_triangle(const Mesh3& mesh, std::int32_t v);

  // Connectivity (rebuilt each call): cell -> neighbours (CSR, sorted), boundary triangles
  // oriented outward, triangles hashed by the grid cells their bounding boxes cover.
  std::span<const std::int32_t> nbr_offset_, nbr_list_;  // the mesh's CSR or the one built here
  std::vector<std::int32_t> own_offset_, own_list_, nbr_cursor_;
  surface::SortScratch<4> face_keys_;  // boundary_faces' scratch
  std::vector<surface::BoundaryFace> faces_;
  std::uint64_t faces_topology_ = 0;  // the Mesh3::topology faces_ belong to (0: none)
  bool faces_invalid_ = false;
  std::vector<std::array<std::int32_t, 3>> boundary_;   // outward oriented
  std::vector<std::uint32_t> tri_offset_, tri_items_, tri_cursor_;
  // Boundary triangles not in the grid (a corner beyond it, or a box over 512 grid cells):
  // every crossing query tests them too.
  std::vector<std::uint32_t> oversized_;
  // Spatial hash of the cells (counting sort into buckets).
  struct Item {  // a hashed cell with its grid cell and position (a bucket scan reads nothing else)
    std::int32_t i, j, k;
    std::uint32_t v;
    double x, y, z;
  };
  // Each cell's grid cell, its three indices together (the tetrahedron scan reads a corner's
  // three at once: one cache line, not three); i = kUnhashed for a cell outside the grid.
  struct GridCell {
    std::int32_t i, j, k;
  };
  std::vector<GridCell> cell_;
  // Dense grid: per grid cell, whether a tested cell lies within one grid cell of it (see
  // mark_near_tested()), and that pass's scratch.
  std::vector<std::uint8_t> near_tested_, scratch_near_;
  void mark_near_tested();
  std::vector<std::uint32_t> bucket_offset_, bucket_cursor_;
  std::vector<Item> bucket_items_;
  std::size_t table_size_ = 0;
  bool dense_ = false;                  // a dense grid g0_ + [0, gx_) × [0, gy_) × [0, gz_)
  std::array<std::int32_t, 3> g0_{};
  std::int64_t gx_ = 0, gy_ = 0, gz_ = 0;
  double h_ = 1, inv_h_ = 1;
  // The bucket of grid cell (i, j, k): its dense index (-1 outside the grid) or its hash.
  std::int64_t bucket_of(std::int32_t i, std::int32_t j, std::int32_t k) const {
    if (!dense_) return static_cast<std::int64_t>(hash_cell3(i, j, k, table_size_));
    const std::int64_t a = std::int64_t(i) - g0_[0], b = std::int64_t(j) - g0_[1], c = std::int64_t(k) - g0_[2];
    if (a < 0 || b < 0 || c < 0 || a >= gx_ || b >= gy_ || c >= gz_) return -1;
    return (c * gy_ + b) * gx_ + a;
  }
  bool hashed_ = false;
  // Per-cell results.
  std::vector<std::int32_t> inside_tet_;
  // find_penetrations' per-chunk geometric hits (cell, tetrahedron) and point tests.
  std::vector<std::vector<std::array<std::uint32_t, 2>>> chunk_hits_;
  std::vector<std::size_t> chunk_tests_;
  std::vector<std::int32_t> hops_;  // -2 not penetrating, -1 unknown yet, else hops
  std::vector<double> depth_, dir_x_, dir_y_, dir_z_;
  std::vector<std::int32_t> wave_, next_wave_;
  std::vector<Contact3> contacts_;
  Stats3 stats_;
};

struct ResponseParams3 {
  double velocity_damping = 1;  // fraction of the approaching normal speed removed
  double stiffness = 1;         // fraction of the depth corrected per application
};

// Applies the contacts in order (Gauss–Seidel). Each moves the vertex along its direction and
// the penetrated tetrahedron's corners back by barycentric weight, all by inverse mass (empty
// mass = unit masses), so Σ m·x and Σ m·v are unchanged; then removes the approaching part of
// the relative velocity along the direction (velocities may be empty: positions only).
void apply(std::span<const Contact3> contacts, std::array<std::span<double>, 3> position,
           std::array<std::span<double>, 3> velocity, std::span<const double> mass,
           const ResponseParams3& params = {});

// Detect and apply until no cell penetrates (or max_iterations); returns the number of
// iterations that found contacts. The mesh's positions are replaced by views of `position`.
int resolve(Detector3& detector, const Mesh3& mesh, std::array<std::span<double>, 3> position,
            std::array<std::span<double>, 3> velocity, std::span<const double> mass, const Params3& params = {},
            const ResponseParams3& response = {}, int max_iterations = 8);

// Point p inside or on tetrahedron abcd (either orientation; a degenerate one contains
// nothing); on success the barycentric coordinates of p.
bool in_tetrahedron(const std::array<double, 3>& p, const std::array<std::array<double, 3>, 4>& t,
                    std::array<double, 4>& weights);

}  // namespace sds::collision
