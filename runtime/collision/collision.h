// Collision detection and response in 2D (spec §5 step 5: a collision response keeps
// non-adjacent parts of the organism from interpenetrating). Plain arrays in, no Complex.
//
// Detection is Teschner et al. 2003 ("Optimized spatial hashing for collision detection of
// deformable objects"): the boundary cells are hashed into integer grid cells of size ~ the
// average boundary edge length, hash(i, j) = (i·73856093 xor j·19349663) mod table size, and
// every triangle (and every boundary edge, inflated by the contact tolerance) looks up the
// cells its bounding box covers. Only triangles near the boundary can hold a boundary cell:
// the detector lists them once and keeps the list, as a Verlet list keeps neighbours, while
// the caller's topology version is the same and no cell has moved half the list's skin (two
// grid cells) — the same contacts as testing every triangle. The table and all scratch arrays
// live in the Detector and are reused, so a warm detector does not allocate (unless the
// organism grew).
//
// Response is penetration-depth style (Heidelberger et al. 2004, simplified for 2D): a
// penetrating cell is pushed out to the closest non-adjacent boundary edge of the region it
// penetrated, by the penetration depth along that edge's normal; the correction is shared
// with the edge's endpoints by inverse mass, so momentum is conserved.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/parallel.h"

namespace sds::collision {

// The organism as plain arrays. Triangles may have either orientation (counter-clockwise is
// the complex's invariant, but physics can invert one for a moment). boundary_edges are the
// edges that belong to exactly one triangle, each once, in either vertex order.
struct Mesh {
  std::span<const double> x, y;       // n cells
  std::span<const double> radius;     // n cells, or empty (then only Params::tolerance counts)
  std::span<const std::array<std::int32_t, 2>> boundary_edges;
  std::span<const std::array<std::int32_t, 3>> triangles;
  // The caller's count of topology changes: when it is not 0 and the same as in the previous
  // detect() (and the cell and triangle counts are too), the triangle incidence is reused.
  std::uint64_t topology_version = 0;
};

struct Params {
  // Contact tolerance of cell v: tolerance + radius_factor · radius[v]. A boundary cell closer
  // than that to a non-adjacent boundary edge is in contact; a penetrating cell is pushed out
  // to that distance. At rest, non-adjacent boundary is at least ~2 edge lengths away.
  double tolerance = 0;
  double radius_factor = 0.5;
  // Grid cell size = cell_factor · (average boundary edge length), at least the largest
  // tolerance. Teschner et al. find the average edge length a good choice.
  double cell_factor = 1;
  // The closest-edge search of a penetrating cell looks this many grid rings out, then falls
  // back to scanning every boundary edge (only for very deep penetrations).
  int max_rings = 16;
};

// One contact: cell `vertex` against boundary edge (a, b), a < b. The closest point of the
// edge is (1 − t)·a + t·b. `normal` is a unit vector: moving the vertex by depth·normal (with
// the edge held) resolves the contact. `inside` is true for a vertex inside a triangle of
// another part (depth = distance to the edge + tolerance), false for a vertex outside but
// closer than the tolerance (depth = tolerance − distance).
struct Contact {
  std::int32_t vertex = -1;
  std::int32_t a = -1, b = -1;
  double t = 0;
  double nx = 0, ny = 0;
  double depth = 0;
  bool inside = false;
  std::int32_t triangle = -1;  // the penetrated triangle (smallest index) when inside, else -1
  friend bool operator==(const Contact&, const Contact&) = default;
};

struct Stats {
  std::size_t boundary_vertices = 0;
  std::size_t table_size = 0;
  double cell_size = 0;
  std::size_t candidate_tests = 0;  // point-in-triangle and point-edge tests done
  std::size_t candidate_triangles = 0;  // triangles near enough to the boundary to be tested
  bool reused_candidates = false;       // the list of the previous call served (nothing moved far)
  std::size_t brute_force_fallbacks = 0;
};

// Finds contacts. At most one contact per boundary cell: a cell inside another part's
// triangle gets its closest non-adjacent boundary edge of that part (connected component);
// otherwise its closest non-adjacent boundary edge within tolerance, if any. A triangle or
// edge is adjacent to cell v if one of its vertices is v or a neighbour of v (an edge of a
// triangle); adjacent ones are never tested (local folds are the mesh stage's business).
// Contacts are sorted by vertex (then edge), independent of the input order of edges and
// triangles and of the hash's iteration order.
class Detector {
 public:
  const std::vector<Contact>& detect(const Mesh& mesh, const Params& params = {});
  const std::vector<Contact>& contacts() const { return contacts_; }
  const Stats& stats() const { return stats_; }
  // Threads for the triangle tests (nullptr: serial; the same contacts either way).
  ChunkRunner* runner = nullptr;

 private:
  bool adjacent_or_self(std::int32_t v, std::int32_t u) const;
  void closest_edge_in_component(const Mesh& mesh, std::int32_t v, std::int32_t component,
                                 const Params& params);

  // Connectivity scratch (rebuilt each call).
  std::vector<std::int32_t> tri_offset_, tri_list_;  // cell -> incident triangles (CSR)
  std::uint64_t topology_version_ = 0;               // the Mesh's, when tri_offset_ was built
  std::size_t tri_triangles_ = 0;                    // and its triangle count
  std::vector<std::int32_t> component_;              // cell -> connected component root
  std::vector<std::array<std::int32_t, 2>> edges_;   // boundary edges, (min, max)
  std::vector<std::int32_t> edge_third_;             // third vertex of the edge's triangle
  std::vector<std::int32_t> boundary_vertices_;  // the boundary edges' cells, increasing
  std::vector<double> tol_;
  // Spatial hash: boundary vertices, then (when needed) boundary edges.
  std::vector<std::int64_t> cell_i_, cell_j_;  // grid cell of each cell (vertex)
  struct Item {  // a hashed vertex with its grid cell (hash collisions are told apart here)
    std::int64_t i, j;
    std::uint32_t v;
  };
  std::vector<std::uint32_t> bucket_offset_, bucket_cursor_;
  std::vector<Item> bucket_items_;
  std::vector<std::uint32_t> edge_offset_, edge_items_;
  std::size_t table_size_ = 0;
  double h_ = 1, inv_h_ = 1;
  // Per-vertex results.
  std::vector<std::uint64_t> occupied_;  // grid cells holding a boundary vertex (bitmap)
  // Candidate triangles (see detect()): the list, the positions it was made for, and its skin
  // (0: none kept). The skin is kSkinCells grid cells.
  static constexpr double kSkinCells = 2;
  std::vector<std::int32_t> candidates_;
  std::vector<std::vector<std::int32_t>> chunk_candidates_;
  std::vector<double> skin_x_, skin_y_, chunk_moved_;
  double skin_ = 0;
  std::vector<std::vector<std::array<std::int32_t, 2>>> chunk_hits_;  // (vertex, triangle) per chunk
  std::vector<std::size_t> chunk_tests_;
  std::vector<std::int32_t> inside_tri_;
  std::vector<double> best_d_;
  std::vector<std::int32_t> best_e_;
  std::vector<Contact> contacts_;
  Stats stats_;
};

struct ResponseParams {
  // Fraction of the normal approach speed removed (1 = perfectly inelastic contact).
  double velocity_damping = 1;
  // Fraction of the depth corrected per application (1 = all of it).
  double stiffness = 1;
};

// Applies the contacts in order (Gauss–Seidel: later contacts see earlier corrections).
// Each contact moves the vertex out along the normal and the edge endpoints back, weighted by
// inverse mass (empty mass = unit masses), so Σ m·x and Σ m·v are unchanged; then removes the
// approaching part of the relative normal velocity with an equal and opposite impulse
// (vx, vy may be empty: positions only).
void apply(std::span<const Contact> contacts, std::span<double> x, std::span<double> y,
           std::span<double> vx, std::span<double> vy, std::span<const double> mass,
           const ResponseParams& params = {});

// Detect and apply until no cell is inside another part (or max_iterations); returns the
// number of iterations that found contacts. mesh supplies the radii and the topology; its x
// and y are replaced by views of x and y.
int resolve(Detector& detector, const Mesh& mesh, std::span<double> x, std::span<double> y,
            std::span<double> vx, std::span<double> vy, std::span<const double> mass,
            const Params& params = {}, const ResponseParams& response = {}, int max_iterations = 8);

// The Teschner hash of grid cell (i, j) in a table of the given size (< 2^32), in 32-bit
// unsigned arithmetic as in the paper (products wrap; a 32-bit modulo is the cheap one).
inline std::size_t hash_cell(std::int64_t i, std::int64_t j, std::size_t table_size) {
  const std::uint32_t hi = static_cast<std::uint32_t>(i) * 73856093u;
  const std::uint32_t hj = static_cast<std::uint32_t>(j) * 19349663u;
  return (hi ^ hj) % static_cast<std::uint32_t>(table_size);
}

}  // namespace sds::collision
