// Deterministic data parallelism for the step: work is cut into chunks whose size depends only
// on the problem (never on the thread count), every reduction is summed per chunk and then over
// the chunks in order, so a result is bit-identical for any number of threads. A ChunkRunner
// (the simulation's persistent thread pool) decides which thread runs which chunk.
#pragma once

#include <cstddef>
#include <functional>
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

}  // namespace sds
