// Deterministic data parallelism for the step: work is cut into chunks whose size depends only
// on the problem (never on the thread count), every reduction is summed per chunk and then over
// the chunks in order, so a result is bit-identical for any number of threads. A ChunkRunner
// (the simulation's persistent thread pool) decides which thread runs which chunk.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace sds {

inline constexpr std::size_t kChunkCells = 4096;  // rows / cells / edges per chunk

inline std::size_t chunk_count(std::size_t n, std::size_t chunk = kChunkCells) {
  return (n + chunk - 1) / chunk;
}
struct ChunkRange {
  std::size_t begin, end;
};
inline ChunkRange chunk_range(std::size_t c, std::size_t n, std::size_t chunk = kChunkCells) {
  const std::size_t b = c * chunk;
  return {b, b + chunk < n ? b + chunk : n};
}

class ChunkRunner {
 public:
  virtual ~ChunkRunner() = default;
  // Calls body(c) exactly once for every c in [0, chunks), possibly concurrently; returns when
  // all calls have returned.
  virtual void run(std::size_t chunks, const std::function<void(std::size_t)>& body) = 0;
};

// body(c) for every chunk, on `runner` if there is one (and more than one chunk), else inline.
template <class Body>
void for_chunks(ChunkRunner* runner, std::size_t chunks, const Body& body) {
  if (runner == nullptr || chunks <= 1) {
    for (std::size_t c = 0; c < chunks; ++c) body(c);
  } else {
    runner->run(chunks, std::function<void(std::size_t)>(std::cref(body)));
  }
}

// body(i) for every i in [0, n), in fixed chunks on the runner's threads.
template <class Body>
void each(ChunkRunner* runner, std::size_t n, const Body& body) {
  for_chunks(runner, chunk_count(n), [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    for (std::size_t i = r.begin; i < r.end; ++i) body(i);
  });
}

// The smallest i in [0, n) with bad(i), or n if there is none: the chunks are scanned in
// parallel and the first chunk with a hit decides (the same answer for any thread count).
template <class Bad>
std::size_t first_where(ChunkRunner* runner, std::size_t n, const Bad& bad) {
  const std::size_t chunks = chunk_count(n);
  std::vector<std::size_t> hit(chunks, n);
  for_chunks(runner, chunks, [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, n);
    for (std::size_t i = r.begin; i < r.end; ++i)
      if (bad(i)) {
        hit[chunk] = i;
        return;
      }
  });
  for (std::size_t h : hit)
    if (h < n) return h;
  return n;
}

// Cells per chunk for passes that visit the elements touching a chunk (chunk_lists()): larger
// than kChunkCells, so that fewer elements lie in two chunks (1.15 visits per tetrahedron on the
// 10^5 sphere).
inline constexpr std::size_t kVisitChunkCells = 8192;

// Per chunk of `chunk_cells` cells, the items (edges, triangles or tetrahedra: K cells each) with
// a cell in that chunk, in increasing order: chunk c's are list[start[c] .. start[c + 1]). A
// counting sort in parallel over fixed chunks of items: each counts per cell chunk, the counts'
// prefix sums (cell chunk major, item chunk minor) are where each writes, so every list is in
// the items' order for any thread count. `counts` is scratch.
template <std::size_t K>
void chunk_lists(ChunkRunner* runner, std::span<const std::array<std::int32_t, K>> items, std::size_t n,
                 std::size_t chunk_cells, std::vector<std::uint32_t>& counts, std::vector<std::int32_t>& start,
                 std::vector<std::int32_t>& list) {
  const std::size_t cell_chunks = chunk_count(n, chunk_cells), item_chunks = chunk_count(items.size());
  counts.assign(item_chunks * cell_chunks, 0);
  // Calls visit(cell chunk) once for each distinct chunk among item i's cells.
  auto chunks_of = [&](std::size_t i, auto&& visit) {
    std::size_t seen[K];
    std::size_t distinct = 0;
    for (std::size_t v = 0; v < K; ++v) {
      const std::size_t c = static_cast<std::size_t>(items[i][v]) / chunk_cells;
      bool again = false;
      for (std::size_t q = 0; q < distinct; ++q) again |= seen[q] == c;
      if (again) continue;
      seen[distinct++] = c;
      visit(c);
    }
  };
  for_chunks(runner, item_chunks, [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, items.size());
    std::uint32_t* count = counts.data() + chunk * cell_chunks;
    for (std::size_t i = r.begin; i < r.end; ++i) chunks_of(i, [&](std::size_t c) { ++count[c]; });
  });
  start.assign(cell_chunks + 1, 0);
  std::uint32_t at = 0;
  for (std::size_t c = 0; c < cell_chunks; ++c) {
    start[c] = static_cast<std::int32_t>(at);
    for (std::size_t q = 0; q < item_chunks; ++q) {
      const std::uint32_t k = counts[q * cell_chunks + c];
      counts[q * cell_chunks + c] = at;
      at += k;
    }
  }
  start[cell_chunks] = static_cast<std::int32_t>(at);
  list.resize(at);
  for_chunks(runner, item_chunks, [&](std::size_t chunk) {
    const ChunkRange r = chunk_range(chunk, items.size());
    std::uint32_t* cursor = counts.data() + chunk * cell_chunks;
    for (std::size_t i = r.begin; i < r.end; ++i)
      chunks_of(i, [&](std::size_t c) { list[cursor[c]++] = static_cast<std::int32_t>(i); });
  });
}

}  // namespace sds
