// The organism's shape: an index-based pure simplicial complex of cells (vertices) and
// simplices (triangles in 2D, tetrahedra in 3D), with per-cell data in structure-of-arrays.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sds {

using CellIndex = std::uint32_t;     // a slot in the cell arrays; recycled after death
using SimplexIndex = std::uint32_t;  // a slot in the simplex array; recycled after removal
using CellId = std::uint64_t;        // stable identity of a cell; never reused
inline constexpr std::uint32_t kNone = 0xffffffffu;
inline constexpr int kMaxDim = 3;

// A simplex is dim+1 cell indices; the unused tail is kNone. The vertex order fixes the
// orientation: a live simplex has positive signed area/volume (spec §6).
using Simplex = std::array<CellIndex, kMaxDim + 1>;

// The complex. Dimension-generic storage: cells and simplices live in slot arrays with free
// lists (LIFO, so recycling is deterministic); cell-to-simplex incidence is a small vector per
// cell maintained incrementally by add_simplex/remove_simplex. Only link_2d and the 2D parts of
// validate() know about triangles. Mutators here are raw: they never check invariants (the
// topology operations do, and validate() reports what is broken).
class Complex {
 public:
  explicit Complex(int dim = 2);

  int dim() const { return dim_; }
  int simplex_size() const { return dim_ + 1; }

  // --- cells ---
  CellIndex add_cell(const double* position, double radius);
  CellIndex add_cell(const Eigen::Vector2d& p, double radius) { return add_cell(p.data(), radius); }
  void remove_cell(CellIndex c);  // raw: the caller removes the cell's simplices first
  bool alive(CellIndex c) const { return c < alive_.size() && alive_[c] != 0; }
  std::size_t cell_slots() const { return alive_.size(); }
  std::size_t cell_count() const { return cell_count_; }
  std::vector<CellIndex> cells() const;  // live cells, increasing slot index

  CellId id(CellIndex c) const { return id_[c]; }
  double radius(CellIndex c) const { return radius_[c]; }
  void set_radius(CellIndex c, double r) { radius_[c] = r; }
  double* position_data(CellIndex c) { return &position_[std::size_t(c) * dim_]; }
  const double* position_data(CellIndex c) const { return &position_[std::size_t(c) * dim_]; }
  Eigen::Map<Eigen::Vector2d> pos2(CellIndex c) { return Eigen::Map<Eigen::Vector2d>(position_data(c)); }
  Eigen::Map<const Eigen::Vector2d> pos2(CellIndex c) const {
    return Eigen::Map<const Eigen::Vector2d>(position_data(c));
  }
  Eigen::Map<Eigen::Vector3d> pos3(CellIndex c) { return Eigen::Map<Eigen::Vector3d>(position_data(c)); }
  // All positions as a dim x cell_slots() matrix (dead slots hold stale values).
  Eigen::Map<Eigen::MatrixXd> positions() {
    return Eigen::Map<Eigen::MatrixXd>(position_.data(), dim_, Eigen::Index(alive_.size()));
  }

  // --- simplices ---
  SimplexIndex add_simplex(const Simplex& s);  // raw: no checks (tests build broken complexes)
  SimplexIndex add_triangle(CellIndex a, CellIndex b, CellIndex c) { return add_simplex({a, b, c, kNone}); }
  void remove_simplex(SimplexIndex s);
  // The same as remove_simplex() on each of removed[0..nr) in order and then add_simplex() on
  // each of added[0..na) in order (same slots, same incidence order), in time linear in the
  // stars involved instead of a search per cell per simplex: the hot path of division. The new
  // slots go to slots_out (na entries) if it is not null. Raw, like the two it replaces.
  void replace_simplices(const SimplexIndex* removed, std::size_t nr, const Simplex* added, std::size_t na,
                         SimplexIndex* slots_out = nullptr);
  bool simplex_alive(SimplexIndex s) const { return s < simplex_.size() && simplex_[s][0] != kNone; }
  const Simplex& simplex(SimplexIndex s) const { return simplex_[s]; }
  std::size_t simplex_slots() const { return simplex_.size(); }
  std::size_t simplex_count() const { return simplex_count_; }
  std::vector<SimplexIndex> simplices() const;  // live simplices, increasing slot index

  // --- queries ---
  const std::vector<SimplexIndex>& incident(CellIndex c) const { return incidence_[c]; }
  std::size_t valence(CellIndex c) const;            // number of neighbours
  std::vector<CellIndex> neighbours(CellIndex c) const;  // sorted, unique
  bool adjacent(CellIndex a, CellIndex b) const;
  double signed_volume(SimplexIndex s) const;  // area in 2D, volume in 3D
  double signed_volume(const Simplex& s) const;
  // The simplices containing every cell of `face` (cells 0..n-1 of it).
  std::vector<SimplexIndex> simplices_containing(const CellIndex* face, int n) const;

  // 2D: the link of c in counter-clockwise order. For an interior cell it is a cycle
  // (ring[0..n-1], face j = (c, ring[j], ring[j+1 mod n])); for a boundary cell a path
  // (ring[0..m], face j = (c, ring[j], ring[j+1]), ring[0] and ring[m] on the boundary).
  // Returns false if the link is neither a single cycle nor a single path.
  bool link_2d(CellIndex c, std::vector<CellIndex>& ring, bool& closed) const;
  // A cell is on the boundary if its link is a path, not a cycle (2D).
  bool on_boundary(CellIndex c) const;

  // 3D: the link of c, one triangle per incident tetrahedron, oriented outward (seen from c,
  // counter-clockwise from outside). Empty for a dead cell.
  void link_3d(CellIndex c, std::vector<std::array<CellIndex, 3>>& tris) const;
  // 3D: what the link of c is (a sphere: interior cell; a disk: boundary cell).
  enum class LinkShape { Sphere, Disk, Invalid };
  LinkShape link_shape_3d(CellIndex c) const;

  // Every violated invariant of spec §6, one human-readable line each; empty when valid.
  std::vector<std::string> validate() const;
  // The same invariants restricted to the stars of `cells` (their simplices, those simplices'
  // faces, and the links of every cell in those stars): a cheap check after a local operation.
  // Pass the cells an operation touched (for a removed cell, its former neighbours).
  std::vector<std::string> validate_star(const CellIndex* cells, std::size_t n) const;

  // Test hook: lets tests corrupt the incidence so validate() can be shown to catch it.
  std::vector<SimplexIndex>& incidence_for_testing(CellIndex c) { return incidence_[c]; }

 private:
  SimplexIndex store_simplex(const Simplex& s);  // a slot (free list first) holding s; no incidence
  void validate_links_2d(std::vector<std::string>& out) const;
  void validate_link(CellIndex c, std::vector<std::string>& out) const;

  int dim_;
  // cell data, structure of arrays (index = CellIndex)
  std::vector<double> position_;  // dim_ doubles per cell, contiguous (Eigen-mappable)
  std::vector<double> radius_;
  std::vector<CellId> id_;
  std::vector<std::uint8_t> alive_;
  std::vector<std::vector<SimplexIndex>> incidence_;
  std::vector<CellIndex> free_cells_;
  std::size_t cell_count_ = 0;
  CellId next_id_ = 0;
  // simplices (dead slot: vertex 0 == kNone)
  std::vector<Simplex> simplex_;
  std::vector<SimplexIndex> free_simplices_;
  std::size_t simplex_count_ = 0;
  std::vector<CellIndex> touched_;  // replace_simplices scratch: cells of the removed simplices
  std::vector<SimplexIndex> gone_;  // replace_simplices scratch: the removed slots
};

// What a set of oriented triangles is, as a surface: a triangulated sphere (closed), a disk
// (one boundary cycle), or neither. Checks every edge is in 1 or 2 triangles, used in opposite
// directions when in 2, that the triangles are edge-connected, and the Euler characteristic
// (2 closed, 1 with boundary), which together exclude pinched vertices. Allocation-free when warm.
Complex::LinkShape classify_surface(const std::array<CellIndex, 3>* tris, std::size_t n);

}  // namespace sds
