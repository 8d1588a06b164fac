#include "sim/adjacency.h"

#include <algorithm>

namespace sds {

void Adjacency::build(const Complex& k) {
  const std::size_t slots = k.cell_slots();
  live.clear();
  compact_of.assign(slots, -1);
  for (CellIndex c = 0; c < slots; ++c)
    if (k.alive(c)) {
      compact_of[c] = static_cast<std::int32_t>(live.size());
      live.push_back(c);
    }
  triangles.clear();
  const std::size_t n = live.size();
  row_start.resize(n + 1);
  neighbour.clear();
  edges.clear();
  opposite.clear();
  boundary_edges.clear();
  on_boundary.assign(n, 0);
  max_valence = 0;
  row_start[0] = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const CellIndex c = live[i];
    scratch_.clear();
    // Triangle (c, u, w) counter-clockwise: edge c->u has w on its left; edge c->w has u on
    // its right (the triangle runs w -> c there).
    auto note = [&](std::int32_t cell, std::int32_t left, std::int32_t right) {
      for (Near& m : scratch_)
        if (m.cell == cell) {
          if (left >= 0) m.left = left;
          if (right >= 0) m.right = right;
          return;
        }
      scratch_.push_back({cell, left, right});
    };
    for (SimplexIndex s : k.incident(c)) {
      const Simplex& t = k.simplex(s);
      const int j = t[0] == c ? 0 : t[1] == c ? 1 : 2;
      const std::int32_t u = compact_of[t[static_cast<std::size_t>((j + 1) % 3)]];
      const std::int32_t w = compact_of[t[static_cast<std::size_t>((j + 2) % 3)]];
      note(u, w, -1);
      note(w, -1, u);
      // Each triangle is listed once, at its smallest cell: the per-cell passes (physics'
      // gather, the diffusion operator) then find a cell's triangles near each other.
      if (static_cast<std::int32_t>(i) < u && static_cast<std::int32_t>(i) < w)
        triangles.push_back({compact_of[t[0]], compact_of[t[1]], compact_of[t[2]]});
    }
    // Insertion sort by neighbour: a handful of entries.
    for (std::size_t a = 1; a < scratch_.size(); ++a) {
      const Near m = scratch_[a];
      std::size_t b = a;
      for (; b > 0 && scratch_[b - 1].cell > m.cell; --b) scratch_[b] = scratch_[b - 1];
      scratch_[b] = m;
    }
    const auto self = static_cast<std::int32_t>(i);
    for (const Near& m : scratch_) {
      neighbour.push_back(m.cell);
      const bool border = m.left < 0 || m.right < 0;
      if (border) on_boundary[i] = 1;
      if (m.cell > self) {
        edges.push_back({self, m.cell});
        opposite.push_back({m.left, m.right});
        if (border) boundary_edges.push_back({self, m.cell});
      }
    }
    row_start[i + 1] = static_cast<std::int32_t>(neighbour.size());
    max_valence = std::max(max_valence, static_cast<int>(scratch_.size()));
  }
  // Each edge (a, b) in both rows: rows are sorted by neighbour, and a's neighbours below a
  // come before those above, so a row lists its edges in increasing edge order. The edges are
  // numbered in the order of the rows' entries to later cells; each row's entries to earlier
  // cells then come in increasing order, its own, so a cursor per row places them (no search).
  cell_edges.resize(neighbour.size());
  fill_.assign(row_start.begin(), row_start.end() - 1);
  std::int32_t edge = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t e = row_start[i];
    while (e < row_start[i + 1] && neighbour[static_cast<std::size_t>(e)] < static_cast<std::int32_t>(i)) ++e;
    for (; e < row_start[i + 1]; ++e, ++edge) {
      cell_edges[static_cast<std::size_t>(e)] = 2 * edge;
      cell_edges[static_cast<std::size_t>(fill_[static_cast<std::size_t>(neighbour[static_cast<std::size_t>(e)])]++)] = 2 * edge + 1;
    }
  }
  // Triangles per cell by a counting sort: increasing triangle order within each cell.
  triangle_start.assign(n + 1, 0);
  for (const auto& t : triangles)
    for (std::int32_t v : t) ++triangle_start[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < n; ++i) triangle_start[i + 1] += triangle_start[i];
  cell_triangles.resize(3 * triangles.size());
  fill_.assign(triangle_start.begin(), triangle_start.end() - 1);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int corner = 0; corner < 3; ++corner)
      cell_triangles[static_cast<std::size_t>(fill_[static_cast<std::size_t>(triangles[t][static_cast<std::size_t>(corner)])]++)] =
          static_cast<std::int32_t>(3 * t + static_cast<std::size_t>(corner));
}

}  // namespace sds
