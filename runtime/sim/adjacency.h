// The 2D complex seen as compact arrays (live cells numbered 0..n-1 in slot order) with the
// connectivity every stage needs: triangles, the sorted neighbour CSR, the edges (each once,
// a < b, sorted) with the cells opposite them, boundary edges and on-boundary flags. Rebuilt
// in one linear pass over the cells' incidence into arrays that keep their capacity, so a
// rebuild allocates nothing once warm and needs no sort beyond each cell's few neighbours.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "complex/complex.h"

namespace sds {

struct Adjacency {
  std::vector<CellIndex> live;                   // compact index -> cell slot (increasing)
  std::vector<std::int32_t> compact_of;          // cell slot -> compact index, -1 if dead
  std::vector<std::array<std::int32_t, 3>> triangles;  // live simplices, compact cells, ordered by their smallest cell
  std::vector<std::int32_t> row_start, neighbour;      // neighbours of i: neighbour[row_start[i]..row_start[i+1]), increasing
  // Every edge once (a < b), sorted by (a, b); opposite[e] = {c, d}: (a, b, c) and (b, a, d)
  // are the triangles on it, counter-clockwise (-1 where the edge has no triangle on that side).
  std::vector<std::array<std::int32_t, 2>> edges, opposite;
  std::vector<std::array<std::int32_t, 2>> boundary_edges;  // the edges with one triangle, same order
  std::vector<std::uint8_t> on_boundary;                    // per compact cell
  // Per cell, for gathering per-edge and per-triangle terms (physics::Connectivity):
  // its edges in increasing edge order as 2·edge + (1 if the cell is the edge's b), in the
  // layout of row_start (the k-th neighbour's edge), and its triangles in increasing order
  // as 3·triangle + corner.
  std::vector<std::int32_t> cell_edges;
  std::vector<std::int32_t> triangle_start, cell_triangles;
  int max_valence = 0;

  std::size_t cells() const { return live.size(); }
  // Rebuilds everything from a 2D complex.
  void build(const Complex& k);

 private:
  struct Near {
    std::int32_t cell, left, right;
  };
  std::vector<Near> scratch_;
  std::vector<std::int32_t> fill_;
};

}  // namespace sds
