#include "sim/adjacency3d.h"

#include <algorithm>

namespace sds {

void Adjacency3::build(const Complex& k, Adjacency& a) {
  const std::size_t slots = k.cell_slots();
  a.live.clear();
  a.compact_of.assign(slots, -1);
  for (CellIndex c = 0; c < slots; ++c)
    if (k.alive(c)) {
      a.compact_of[c] = static_cast<std::int32_t>(a.live.size());
      a.live.push_back(c);
    }
  const std::size_t n = a.live.size();
  // Tetrahedra in slot order, compact corners; incidence by counting.
  tets.clear();
  tet_start.assign(n + 1, 0);
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
    if (!k.simplex_alive(s)) continue;
    const Simplex& t = k.simplex(s);
    std::array<std::int32_t, 4> q;
    for (std::size_t j = 0; j < 4; ++j) {
      q[j] = a.compact_of[t[j]];
      ++tet_start[static_cast<std::size_t>(q[j]) + 1];
    }
    tets.push_back(q);
  }
  for (std::size_t i = 0; i < n; ++i) tet_start[i + 1] += tet_start[i];
  cell_tets.resize(static_cast<std::size_t>(tet_start[n]));
  fill_.assign(tet_start.begin(), tet_start.end() - 1);
  for (std::size_t t = 0; t < tets.size(); ++t)
    for (std::size_t j = 0; j < 4; ++j)
      cell_tets[static_cast<std::size_t>(fill_[static_cast<std::size_t>(tets[t][j])]++)] =
          static_cast<std::int32_t>(4 * t + j);

  // Per cell: neighbours = the other corners of its tetrahedra (sorted, unique). On the boundary
  // is read off the counts (the link of a cell is a triangulated sphere or disk, spec §6): a
  // sphere of V vertices has F = 2V - 4 triangles (Euler, every edge in two); a disk with B >= 3
  // boundary edges has F = 2V - 2 - B, never 2V - 4.
  a.row_start.resize(n + 1);
  a.row_start[0] = 0;
  a.neighbour.clear();
  a.on_boundary.assign(n, 0);
  a.max_valence = 0;
  for (std::size_t i = 0; i < n; ++i) {
    corners_.clear();
    for (std::int32_t e = tet_start[i]; e < tet_start[i + 1]; ++e) {
      const auto& t = tets[static_cast<std::size_t>(cell_tets[static_cast<std::size_t>(e)] / 4)];
      const int me = cell_tets[static_cast<std::size_t>(e)] % 4;
      for (int j = 0; j < 4; ++j)
        if (j != me) corners_.push_back(t[static_cast<std::size_t>(j)]);
    }
    std::sort(corners_.begin(), corners_.end());
    corners_.erase(std::unique(corners_.begin(), corners_.end()), corners_.end());
    a.neighbour.insert(a.neighbour.end(), corners_.begin(), corners_.end());
    a.row_start[i + 1] = static_cast<std::int32_t>(a.neighbour.size());
    const auto valence = static_cast<std::int32_t>(corners_.size());
    a.max_valence = std::max(a.max_valence, static_cast<int>(valence));
    a.on_boundary[i] = tet_start[i + 1] - tet_start[i] != 2 * valence - 4;
  }
  // Edges (a < b) in (a, b) order; cell_edges in the layout of row_start as 2·edge + side.
  a.edges.clear();
  a.cell_edges.resize(a.neighbour.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t e = a.row_start[i]; e < a.row_start[i + 1]; ++e) {
      const std::int32_t j = a.neighbour[static_cast<std::size_t>(e)];
      if (j <= static_cast<std::int32_t>(i)) continue;
      a.cell_edges[static_cast<std::size_t>(e)] = static_cast<std::int32_t>(2 * a.edges.size());
      a.edges.push_back({static_cast<std::int32_t>(i), j});
    }
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t e = a.row_start[i]; e < a.row_start[i + 1]; ++e) {
      const std::int32_t j = a.neighbour[static_cast<std::size_t>(e)];
      if (j >= static_cast<std::int32_t>(i)) continue;
      const auto b = a.neighbour.begin() + a.row_start[static_cast<std::size_t>(j)];
      const auto end = a.neighbour.begin() + a.row_start[static_cast<std::size_t>(j) + 1];
      const auto at = std::lower_bound(b, end, static_cast<std::int32_t>(i));
      a.cell_edges[static_cast<std::size_t>(e)] = a.cell_edges[static_cast<std::size_t>(at - a.neighbour.begin())] + 1;
    }
  a.triangles.clear();
  a.opposite.clear();
  a.boundary_edges.clear();
  a.triangle_start.clear();
  a.cell_triangles.clear();
}

}  // namespace sds
