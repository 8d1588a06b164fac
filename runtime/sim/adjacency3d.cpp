#include "sim/adjacency3d.h"

#include <algorithm>
#include <atomic>

namespace sds {

namespace {
std::atomic<std::uint64_t> build_generation{0};
}  // namespace

// Marks in changed_ the corners (compact) of every tetrahedron that differs between the complex
// and the previous build (a.compact_of already this build's, the same numbering): a slot alive in
// one and not the other, or holding other cells. Reads the previous build's tets, tet_slot and
// compact_tet_ before they are rewritten; a cell none of whose tetrahedra changed has the
// previous build's neighbours, valence and boundary flag. compact_tet_ of a slot dead in the
// previous build is stale: the slot was alive there only if tet_slot names it back.
void Adjacency3::mark_changed_cells(const Complex& k, const Adjacency& a) {
  changed_.assign(a.live.size(), 0);
  const std::size_t slots = k.simplex_slots(), before = compact_tet_.size();
  for (std::size_t s = 0; s < std::max(slots, before); ++s) {
    const std::array<std::int32_t, 4>* old_tet = nullptr;
    if (s < before) {
      const auto c = static_cast<std::size_t>(compact_tet_[s]);
      if (c < tets.size() && tet_slot[c] == static_cast<std::int32_t>(s)) old_tet = &tets[c];
    }
    const Simplex* now = s < slots && k.simplex_alive(static_cast<SimplexIndex>(s)) ? &k.simplex(static_cast<SimplexIndex>(s)) : nullptr;
    auto compact = [&](std::size_t j) { return a.compact_of[(*now)[j]]; };
    if (now && old_tet && compact(0) == (*old_tet)[0] && compact(1) == (*old_tet)[1] &&
        compact(2) == (*old_tet)[2] && compact(3) == (*old_tet)[3])
      continue;  // (also: dead in both)
    if (now)
      for (std::size_t j = 0; j < 4; ++j) changed_[static_cast<std::size_t>(compact(j))] = 1;
    if (old_tet)
      for (std::int32_t v : *old_tet) changed_[static_cast<std::size_t>(v)] = 1;
  }
}

void Adjacency3::build(const Complex& k, Adjacency& a, ChunkRunner* runner) {
  const std::size_t slots = k.cell_slots();
  a.live.clear();
  a.compact_of.assign(slots, -1);
  for (CellIndex c = 0; c < slots; ++c)
    if (k.alive(c)) {
      a.compact_of[c] = static_cast<std::int32_t>(a.live.size());
      a.live.push_back(c);
    }
  const std::size_t n = a.live.size();
  // The previous build's rows stay valid for every cell whose tetrahedra did not change, if the
  // live cells are the same (so are their compact numbers): compare, before anything is rebuilt.
  const bool reuse = built_ && prev_live_ == a.live;
  reused_rows = 0;
  if (reuse) {
    mark_changed_cells(k, a);
    reused_rows = n - static_cast<std::size_t>(std::count(changed_.begin(), changed_.end(), 1));
  }
  // Tetrahedra in slot order, compact corners: each chunk of slots counts its live ones, then
  // writes them at its offset (the serial order, in parallel).
  const std::size_t simplex_slots = k.simplex_slots(), slot_chunks = chunk_count(simplex_slots);
  chunk_live_.assign(slot_chunks + 1, 0);
  for_chunks(runner, slot_chunks, [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, simplex_slots);
    std::size_t live = 0;
    for (std::size_t s = r.begin; s < r.end; ++s) live += k.simplex_alive(static_cast<SimplexIndex>(s));
    chunk_live_[chunk + 1] = live;
  });
  for (std::size_t c = 0; c < slot_chunks; ++c) chunk_live_[c + 1] += chunk_live_[c];
  tets.resize(chunk_live_[slot_chunks]);
  prev_tet_slot_.swap(tet_slot);  // (the last build's, for renumbering its incidence below)
  tet_slot.resize(tets.size());
  compact_tet_.resize(simplex_slots);
  for_chunks(runner, slot_chunks, [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, simplex_slots);
    std::size_t out = chunk_live_[chunk];
    for (std::size_t s = r.begin; s < r.end; ++s) {
      if (!k.simplex_alive(static_cast<SimplexIndex>(s))) continue;
      const Simplex& t = k.simplex(static_cast<SimplexIndex>(s));
      for (std::size_t j = 0; j < 4; ++j) tets[out][j] = a.compact_of[t[j]];
      tet_slot[out] = static_cast<std::int32_t>(s);
      compact_tet_[s] = static_cast<std::int32_t>(out++);
    }
  });
  // Incidence: cell i's tetrahedra as 4·tet + corner in increasing tet.
  prev_tet_start_.swap(tet_start);  // (read below where a cell's incidence and places are reused)
  prev_cell_tets_.swap(cell_tets);
  const std::size_t chunks = chunk_count(n);
  if (reuse && prev_tet_start_.size() == n + 1 && prev_cell_tets_.size() == static_cast<std::size_t>(prev_tet_start_[n])) {
    // After flips: a cell whose tetrahedra did not change has the last build's list renumbered
    // (compact numbers keep their order, so it stays increasing), in parallel; the others' come
    // from the complex's incidence, sorted. The counting sort's lists (the same arrays).
    renumbered_.resize(prev_tet_slot_.size());
    for_chunks(runner, chunk_count(renumbered_.size()), [&](std::size_t chunk) {
      const ChunkRange r = chunk_range(chunk, renumbered_.size());
      for (std::size_t t = r.begin; t < r.end; ++t) {
        const auto slot = static_cast<std::size_t>(prev_tet_slot_[t]);
        renumbered_[t] = slot < simplex_slots ? compact_tet_[slot] : -1;  // (read for unchanged cells' tetrahedra only)
      }
    });
    tet_start.resize(n + 1);
    tet_start[0] = 0;
    for_chunks(runner, chunks, [&](std::size_t chunk) {
      const ChunkRange r = chunk_range(chunk, n);
      for (std::size_t i = r.begin; i < r.end; ++i)
        tet_start[i + 1] = changed_[i] ? static_cast<std::int32_t>(k.incident(a.live[i]).size())
                                       : prev_tet_start_[i + 1] - prev_tet_start_[i];
    });
    for (std::size_t i = 0; i < n; ++i) tet_start[i + 1] += tet_start[i];
    cell_tets.resize(static_cast<std::size_t>(tet_start[n]));
    for_chunks(runner, chunks, [&](std::size_t chunk) {
      const ChunkRange r = chunk_range(chunk, n);
      for (std::size_t i = r.begin; i < r.end; ++i) {
        std::int32_t* out = cell_tets.data() + tet_start[i];
        if (!changed_[i]) {
          for (std::int32_t e = prev_tet_start_[i]; e < prev_tet_start_[i + 1]; ++e) {
            const std::int32_t item = prev_cell_tets_[static_cast<std::size_t>(e)];
            *out++ = 4 * renumbered_[static_cast<std::size_t>(item / 4)] + item % 4;
          }
          continue;
        }
        const CellIndex c = a.live[i];
        for (SimplexIndex sx : k.incident(c)) {
          const Simplex& t = k.simplex(sx);
          const int corner = t[0] == c ? 0 : t[1] == c ? 1 : t[2] == c ? 2 : 3;
          *out++ = 4 * compact_tet_[sx] + corner;
        }
        std::sort(cell_tets.data() + tet_start[i], out);
      }
    });
  } else {
    // A counting sort of the tetrahedra's corners: counts, their prefix sums, then one pass over
    // tets in order, so every cell's list comes out increasing (no per-cell gather from the
    // complex, no sort).
    tet_start.assign(n + 1, 0);
    for (const auto& t : tets)
      for (std::int32_t v : t) ++tet_start[static_cast<std::size_t>(v) + 1];
    for (std::size_t i = 0; i < n; ++i) tet_start[i + 1] += tet_start[i];
    cell_tets.resize(static_cast<std::size_t>(tet_start[n]));
    cursor_.assign(tet_start.begin(), tet_start.end() - 1);
    for (std::size_t t = 0; t < tets.size(); ++t)
      for (int j = 0; j < 4; ++j)
        cell_tets[static_cast<std::size_t>(cursor_[static_cast<std::size_t>(tets[t][static_cast<std::size_t>(j)])]++)] =
            static_cast<std::int32_t>(4 * t) + j;
  }

  // Per cell: neighbours = the other corners of its tetrahedra (sorted, unique), in fixed
  // chunks of cells into per-chunk lists. On the boundary is read off the counts (the link of a
  // cell is a triangulated sphere or disk, spec §6): a sphere of V vertices has F = 2V - 4
  // triangles (Euler, every edge in two); a disk with B >= 3 boundary edges has F = 2V - 2 - B,
  // never 2V - 4.
  chunk_neighbours_.swap(prev_chunk_neighbours_);  // the previous rows, read where a row is reused
  if (chunk_neighbours_.size() < chunks) chunk_neighbours_.resize(chunks);
  chunk_max_valence_.assign(chunks, 0);
  a.row_start.resize(n + 1);
  a.row_start[0] = 0;
  a.on_boundary.resize(n);
  upper_.resize(n + 1);
  upper_[0] = 0;
  // Duplicates are told by a per-thread stamp per cell: this build's generation (unique over
  // every build of every Adjacency3, in the high 32 bits) and the cell.
  const std::uint64_t generation = (++build_generation) << 32;
  // With the rows, per incidence the places in the cell's row of its tetrahedron's other three
  // corners: a reused row's are the previous build's (the same row, and the cell's tetrahedra in
  // the same order: their compact numbers keep their order), a recomputed row's looked up in it.
  // None after a build on other live cells (a division or death: nothing to reuse, and a step
  // with divisions is often followed by more; the operator then looks the columns up itself, at
  // about the cost of finding them here), nor when a row is longer than a byte can index.
  prev_tet_offsets_.swap(tet_offsets);
  if (reuse) tet_offsets.resize(cell_tets.size());
  else tet_offsets.clear();
  const bool offsets_from_prev = reuse && prev_tet_start_.size() == n + 1 &&
                                 prev_tet_offsets_.size() == static_cast<std::size_t>(prev_tet_start_[n]);
  std::atomic<bool> too_long{false};
  for_chunks(runner, chunks, [&](std::size_t chunk) {
    thread_local std::vector<std::uint64_t> marks;
    if (marks.size() < n) marks.resize(n, 0);
    std::uint64_t* mark = marks.data();
    thread_local std::vector<std::int32_t> places;  // the place of column j in the current row
    if (reuse && places.size() < n) places.resize(n);
    std::int32_t* place = places.data();
    const ChunkRange r = chunk_range(chunk, n);
    std::vector<std::int32_t>& out = chunk_neighbours_[chunk];
    out.clear();
    int max_valence = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const std::size_t first = out.size();
      if (reuse && !changed_[i]) {
        // Its tetrahedra are the previous build's: so is its row (sorted already).
        const std::vector<std::int32_t>& before = prev_chunk_neighbours_[chunk];
        const auto from = before.begin() + (prev_row_start_[i] - prev_row_start_[r.begin]);
        out.insert(out.end(), from, from + (prev_row_start_[i + 1] - prev_row_start_[i]));
      } else {
        const std::uint64_t stamp = generation | i;
        for (std::int32_t e = tet_start[i]; e < tet_start[i + 1]; ++e) {
          const auto& t = tets[static_cast<std::size_t>(cell_tets[static_cast<std::size_t>(e)] / 4)];
          const int me = cell_tets[static_cast<std::size_t>(e)] % 4;
          for (int j = 0; j < 4; ++j) {
            const std::size_t v = static_cast<std::size_t>(t[static_cast<std::size_t>(j)]);
            if (j == me || mark[v] == stamp) continue;
            mark[v] = stamp;
            out.push_back(static_cast<std::int32_t>(v));
          }
        }
        // Insertion sort: a row is short (about 14), and mostly in order already.
        for (std::size_t x = first + 1; x < out.size(); ++x) {
          const std::int32_t v = out[x];
          std::size_t y = x;
          for (; y > first && out[y - 1] > v; --y) out[y] = out[y - 1];
          out[y] = v;
        }
      }
      if (reuse && !changed_[i] && offsets_from_prev) {
        std::copy_n(prev_tet_offsets_.begin() + prev_tet_start_[i], tet_start[i + 1] - tet_start[i],
                    tet_offsets.begin() + tet_start[i]);
      } else if (reuse && out.size() - first <= 256) {
        for (std::size_t x = first; x < out.size(); ++x) place[out[x]] = static_cast<std::int32_t>(x - first);
        for (std::int32_t e = tet_start[i]; e < tet_start[i + 1]; ++e) {
          const std::int32_t item = cell_tets[static_cast<std::size_t>(e)];
          const auto& t = tets[static_cast<std::size_t>(item / 4)];
          const int me = item % 4;
          diffusion::RowOffsets& at = tet_offsets[static_cast<std::size_t>(e)];
          for (int q = 0; q < 3; ++q)
            at[static_cast<std::size_t>(q)] = static_cast<std::uint8_t>(place[t[static_cast<std::size_t>(diffusion::kOtherCorners[me][q])]]);
          at[3] = 0;
        }
      } else if (reuse) {
        too_long.store(true, std::memory_order_relaxed);
      }
      const auto valence = static_cast<std::int32_t>(out.size() - first);
      max_valence = std::max(max_valence, static_cast<int>(valence));
      a.row_start[i + 1] = valence;
      upper_[i + 1] = static_cast<std::int32_t>(out.end() - std::upper_bound(out.begin() + static_cast<std::ptrdiff_t>(first),
                                                                            out.end(), static_cast<std::int32_t>(i)));
      a.on_boundary[i] = tet_start[i + 1] - tet_start[i] != 2 * valence - 4;
    }
    chunk_max_valence_[chunk] = max_valence;
  });
  if (too_long.load()) tet_offsets.clear();
  a.max_valence = 0;
  for (int v : chunk_max_valence_) a.max_valence = std::max(a.max_valence, v);
  for (std::size_t i = 0; i < n; ++i) {
    a.row_start[i + 1] += a.row_start[i];
    upper_[i + 1] += upper_[i];  // the first edge (i, j > i) of row i
  }
  prev_live_.assign(a.live.begin(), a.live.end());
  prev_row_start_.assign(a.row_start.begin(), a.row_start.end());  // (the rows stay in chunk_neighbours_)
  built_ = true;
  // Edges (a < b) in (a, b) order; cell_edges in the layout of row_start as 2·edge + side:
  // first each row's edges to later cells, then (they must exist) those to earlier ones.
  a.neighbour.resize(static_cast<std::size_t>(a.row_start[n]));
  a.cell_edges.resize(a.neighbour.size());
  a.edges.resize(static_cast<std::size_t>(upper_[n]));
  for_chunks(runner, chunks, [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    const std::vector<std::int32_t>& list = chunk_neighbours_[chunk];
    std::copy(list.begin(), list.end(), a.neighbour.begin() + a.row_start[r.begin]);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      std::int32_t edge = upper_[i];
      for (std::int32_t e = a.row_start[i]; e < a.row_start[i + 1]; ++e) {
        const std::int32_t j = a.neighbour[static_cast<std::size_t>(e)];
        if (j <= static_cast<std::int32_t>(i)) continue;
        a.cell_edges[static_cast<std::size_t>(e)] = 2 * edge;
        a.edges[static_cast<std::size_t>(edge++)] = {static_cast<std::int32_t>(i), j};
      }
    }
  });
  // Each row's entries to earlier cells, from the edges to later ones in one serial pass in
  // increasing cell: row j's earlier cells i come in increasing order, the order of its sorted
  // row, so a cursor per row places them (no search; serial, and still cheaper than the
  // parallel binary search it replaced: on the 10^5-cell sphere, 1 thread, 30.9 -> 18.1 ms a build).
  cursor_.assign(a.row_start.begin(), a.row_start.end() - 1);
  const std::int32_t* row_start = a.row_start.data();
  const std::int32_t* neighbour = a.neighbour.data();
  std::int32_t* cell_edges = a.cell_edges.data();
  std::int32_t* cursor = cursor_.data();
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t e = row_start[i + 1] - (upper_[i + 1] - upper_[i]); e < row_start[i + 1]; ++e)
      cell_edges[cursor[neighbour[e]]++] = cell_edges[e] + 1;
  a.triangles.clear();
  a.opposite.clear();
  a.boundary_edges.clear();
  a.triangle_start.clear();
  a.cell_triangles.clear();
}

}  // namespace sds
