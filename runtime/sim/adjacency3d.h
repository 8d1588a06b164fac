// The 3D (tetrahedral) complex seen as compact arrays, the counterpart of adjacency.h: live
// cells numbered 0..n-1 in slot order, the neighbour CSR, the edges (each once, a < b,
// sorted), the on-boundary flags — written into the same Adjacency the 2D step uses, so the
// dimension-free parts of the step (kernel inputs, the diffusion loop) read one structure —
// and the tetrahedra with each cell's incidence for physics::Connectivity<3>: the tetrahedra
// from one pass over the simplex slots, each cell's incidence by a counting sort of their
// corners (after flips: a cell whose tetrahedra did not change has the last build's, renumbered,
// in parallel), the neighbour rows from that incidence, into arrays that keep their capacity (no
// allocation once warm).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "complex/complex.h"
#include "diffusion/diffusion.h"
#include "sim/adjacency.h"
#include "sim/parallel.h"

namespace sds {

struct Adjacency3 {
  std::vector<std::array<std::int32_t, 4>> tets;  // live simplices in slot order, compact cells
  std::vector<std::int32_t> tet_slot;              // each one's simplex slot in the complex
  // Cell i's tetrahedra in increasing order as 4·tet + corner (physics' gathered force pass).
  std::vector<std::int32_t> tet_start, cell_tets;
  // Per entry of cell_tets (cell i, tetrahedron t): the places in i's neighbour row (from
  // row_start[i]) of t's other three corners, in increasing corner order (the fourth byte 0), for
  // the diffusion operator's row pass. Only from a build on the last build's live cells (flips:
  // each cell whose tetrahedra did not change takes the last build's, the others look theirs
  // up); empty after any other build (the first, a division or death) or when a row is longer
  // than a byte can index.
  std::vector<diffusion::RowOffsets> tet_offsets;

  // Rebuilds common (live, compact_of, row_start, neighbour, edges, cell_edges, on_boundary,
  // max_valence; the 2D-only triangles/opposite/boundary_edges emptied) and this from a 3D complex.
  // The per-cell passes run in fixed chunks on `runner` (nullptr: inline); the same arrays for
  // any thread count.
  // A build after one on the same live cells (a flip, not a division or death) takes the
  // neighbour rows and the incidence (renumbered) of every cell whose tetrahedra are unchanged
  // from the last one instead of from its tetrahedra: the same arrays either way.
  void build(const Complex& k, Adjacency& common, ChunkRunner* runner = nullptr);
  std::size_t reused_rows = 0;  // rows the last build took from the one before (for tests, benchmarks)

 private:
  std::vector<std::size_t> chunk_live_;                  // live simplices before each slot chunk (scratch)
  std::vector<std::int32_t> compact_tet_;                // per simplex slot, its index in tets (scratch)
  std::vector<std::vector<std::int32_t>> chunk_neighbours_;  // per cell chunk, its rows (scratch)
  std::vector<int> chunk_max_valence_;
  std::vector<std::int32_t> upper_;                      // per cell, its first edge (scratch)
  std::vector<std::int32_t> cursor_;                     // per cell, the next free place in cell_tets, then in its row (scratch)
  // The previous build, for reusing the neighbour rows of cells whose tetrahedra are unchanged
  // (a flip touches a few cells; the rows cost most of a build): its live cells, row starts and
  // per-chunk rows, and per cell whether any of its tetrahedra changed since.
  bool built_ = false;
  std::vector<CellIndex> prev_live_;
  std::vector<std::int32_t> prev_row_start_;
  std::vector<std::vector<std::int32_t>> prev_chunk_neighbours_;
  std::vector<std::uint8_t> changed_;
  std::vector<std::int32_t> prev_tet_start_, prev_cell_tets_, prev_tet_slot_;  // its incidence, tet_slot
  std::vector<std::int32_t> renumbered_;  // per tetrahedron of it, its number in this build (scratch)
  std::vector<diffusion::RowOffsets> prev_tet_offsets_;     // its tet_offsets
  void mark_changed_cells(const Complex& k, const Adjacency& a);
};

}  // namespace sds
