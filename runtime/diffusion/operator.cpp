// Weight builders of the diffusion operator: cotangent weights and dual measures per simplex,
// merged into a symmetric CSR of cell-to-cell weights.
#include "diffusion/diffusion.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sds::diffusion {
namespace {

struct EdgeWeight {
  std::int32_t a, b;  // a < b
  double w;
};

EdgeWeight edge(std::int32_t i, std::int32_t j, double w) {
  return i < j ? EdgeWeight{i, j, w} : EdgeWeight{j, i, w};
}

// Sorts and merges per-simplex contributions, clamps negative sums to 0, and lays the
// result out as a symmetric CSR with sorted columns.
void assemble(std::vector<EdgeWeight>& contributions, Operator& op) {
  std::sort(contributions.begin(), contributions.end(), [](const EdgeWeight& l, const EdgeWeight& r) {
    return l.a != r.a ? l.a < r.a : l.b < r.b;
  });
  std::vector<EdgeWeight> edges;
  edges.reserve(contributions.size() / 2 + 1);
  for (const EdgeWeight& c : contributions) {
    if (!edges.empty() && edges.back().a == c.a && edges.back().b == c.b)
      edges.back().w += c.w;
    else
      edges.push_back(c);
  }
  op.row_start.assign(op.cells + 1, 0);
  for (EdgeWeight& e : edges) {
    if (e.w < 0) {
      e.w = 0;
      ++op.clamped_edges;
    }
    ++op.row_start[e.a + 1];
    ++op.row_start[e.b + 1];
  }
  std::partial_sum(op.row_start.begin(), op.row_start.end(), op.row_start.begin());
  op.neighbour.resize(op.row_start[op.cells]);
  op.weight.resize(op.row_start[op.cells]);
  // Edges sorted by (a, b): row r receives its columns < r (from edges (c, r)) before its
  // columns > r (from edges (r, c)), each in increasing order, so every row ends up sorted.
  std::vector<std::int32_t> fill(op.row_start.begin(), op.row_start.end() - 1);
  for (const EdgeWeight& e : edges) {
    op.neighbour[fill[e.a]] = e.b;
    op.weight[fill[e.a]++] = e.w;
    op.neighbour[fill[e.b]] = e.a;
    op.weight[fill[e.b]++] = e.w;
  }
}

// A cell outside every simplex (or only in degenerate ones) has no dual region; give it a
// tiny positive measure so the system stays definite (it then only decays).
void guard_volumes(Operator& op) {
  double total = 0;
  for (double v : op.volume) total += v;
  const double floor = op.cells > 0 && total > 0 ? 1e-12 * total / op.cells : 1.0;
  for (double& v : op.volume)
    if (!(v > 0)) v = floor;
}

}  // namespace

namespace {

// The first pass of an in-place update: sizes op's arrays, computes every simplex's terms
// into terms[s] in fixed chunks on `runner` (compute(s, out) returns false for a degenerate
// simplex), chunk c's degenerate count into counts[c][0]; counts has a slot per chunk of
// either pass. Returns the number of cell chunks for the second (per-cell) pass.
template <class Terms, class Compute>
std::size_t simplex_pass(Operator& op, std::size_t count, std::vector<Terms>& terms,
                         std::vector<std::array<int, 3>>& counts, ChunkRunner* runner, Compute&& compute) {
  const std::size_t n = static_cast<std::size_t>(op.cells);
  terms.resize(count);
  op.volume.resize(n);
  op.weight.resize(static_cast<std::size_t>(op.row_start[n]));
  const std::size_t simplex_chunks = chunk_count(count), cell_chunks = chunk_count(n);
  counts.assign(std::max(simplex_chunks, cell_chunks), {0, 0, 0});
  for_chunks(runner, simplex_chunks, [&](std::size_t c) {
    const ChunkRange r = chunk_range(c, count);
    int degenerate = 0;
    for (std::size_t s = r.begin; s < r.end; ++s) degenerate += !compute(s, terms[s]);
    counts[c][0] = degenerate;
  });
  return cell_chunks;
}

// After the row pass: the chunks' counts (degenerate simplices, clamped row entries, cells whose
// measure is not positive) into op, and the guard for those measures.
void settle_counts(Operator& op, const std::vector<std::array<int, 3>>& counts) {
  int degenerate = 0, clamped = 0, nonpositive = 0;
  for (const auto& k : counts) {
    degenerate += k[0];
    clamped += k[1];
    nonpositive += k[2];
  }
  op.degenerate_simplices = degenerate;
  op.clamped_edges = clamped / 2;  // each edge is stored twice, once per row
  if (nonpositive > 0) guard_volumes(op);  // (two serial passes, only when needed)
}

}  // namespace

double Operator::total_volume() const {
  return std::accumulate(volume.begin(), volume.end(), 0.0);
}

double Operator::amount(std::span<const double> p) const {
  double sum = 0;
  for (int i = 0; i < cells; ++i) sum += volume[i] * p[i];
  return sum;
}

namespace {

// Position of column j in row i of a sorted CSR (the row holds it).
inline std::int32_t entry(const Operator& op, std::int32_t i, std::int32_t j) {
  std::int32_t e = op.row_start[i];
  while (op.neighbour[e] != j) ++e;
  return e;
}

}  // namespace

void index_triangles_2d(std::span<const std::array<std::int32_t, 3>> triangles, const Operator& op,
                        std::vector<std::array<std::int32_t, 6>>& entries) {
  entries.resize(triangles.size());
  for (std::size_t s = 0; s < triangles.size(); ++s) {
    const auto& t = triangles[s];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t i = t[(k + 1) % 3], j = t[(k + 2) % 3];
      entries[s][2 * k] = entry(op, i, j);
      entries[s][2 * k + 1] = entry(op, j, i);
    }
  }
}

void index_incidence_2d(std::span<const std::array<std::int32_t, 3>> triangles,
                        std::span<const std::int32_t> triangle_start, std::span<const std::int32_t> cell_triangles,
                        const Operator& op, std::vector<std::array<std::int32_t, 2>>& places, ChunkRunner* runner) {
  const std::size_t n = static_cast<std::size_t>(op.cells);
  places.resize(cell_triangles.size());
  for_chunks(runner, chunk_count(n), [&](std::size_t c) {
    // at[j]: the position of column j in the current row (set for the row's columns, the only
    // ones read; stale elsewhere).
    thread_local std::vector<std::int32_t> position;
    if (position.size() < n) position.resize(n);
    std::int32_t* at = position.data();
    const ChunkRange r = chunk_range(c, n);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      for (std::int32_t e = op.row_start[i]; e < op.row_start[i + 1]; ++e) at[op.neighbour[static_cast<std::size_t>(e)]] = e;
      // Cell i at corner a of triangle t: (t[a], t[a+1]) is the edge opposite corner a+2
      // (entries[t][2(a+2)]); (t[a], t[a+2]), opposite corner a+1, is the reverse of that edge's
      // (i, j) (entries[t][2(a+1) + 1]).
      for (std::int32_t q = triangle_start[i]; q < triangle_start[i + 1]; ++q) {
        const auto item = static_cast<std::size_t>(cell_triangles[static_cast<std::size_t>(q)]);
        const std::size_t t = item / 3, a = item % 3, next = (a + 1) % 3, last = (a + 2) % 3;
        places[static_cast<std::size_t>(q)] = {at[triangles[t][next]], at[triangles[t][last]]};
      }
    }
  });
}

namespace {

// Triangle t's half-cotangent weight at each corner (the weight its opposite edge gets from
// t) and each corner's share of the mixed Voronoi area; false (and zeros) if degenerate.
bool triangle_terms(std::span<const double> x, std::span<const double> y, const std::array<std::int32_t, 3>& t,
                    std::array<double, 6>& out) {
  const double px[3] = {x[t[0]], x[t[1]], x[t[2]]};
  const double py[3] = {y[t[0]], y[t[1]], y[t[2]]};
  const double twice_area = std::abs((px[1] - px[0]) * (py[2] - py[0]) - (py[1] - py[0]) * (px[2] - px[0]));
  if (!(twice_area > 0)) {
    out.fill(0.0);
    return false;
  }
  double cot[3], len2_opposite[3];
  bool obtuse_at[3];
  for (int k = 0; k < 3; ++k) {  // corner k, opposite edge (k+1, k+2)
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double ux = px[i] - px[k], uy = py[i] - py[k];
    const double vx = px[j] - px[k], vy = py[j] - py[k];
    const double dot = ux * vx + uy * vy;
    cot[k] = dot / twice_area;  // |u × v| = twice the area
    obtuse_at[k] = dot < 0;
    len2_opposite[k] = (px[j] - px[i]) * (px[j] - px[i]) + (py[j] - py[i]) * (py[j] - py[i]);
    out[k] = 0.5 * cot[k];
  }
  const double area = 0.5 * twice_area;
  const bool obtuse = obtuse_at[0] || obtuse_at[1] || obtuse_at[2];
  for (int k = 0; k < 3; ++k) {
    if (obtuse) {
      out[3 + k] = obtuse_at[k] ? area / 2 : area / 4;
    } else {  // Voronoi part: the edges k–(k+1) and k–(k+2), each seen from its opposite corner
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      out[3 + k] = (len2_opposite[j] * cot[j] + len2_opposite[i] * cot[i]) / 8;
    }
  }
  return true;
}

}  // namespace

void update_operator_2d(std::span<const double> x, std::span<const double> y,
                        std::span<const std::array<std::int32_t, 3>> triangles, Operator& op,
                        std::span<const std::array<std::int32_t, 6>> entries) {
  const bool indexed = entries.size() == triangles.size();
  op.volume.assign(op.cells, 0.0);
  op.weight.assign(op.row_start[op.cells], 0.0);
  op.clamped_edges = 0;
  op.degenerate_simplices = 0;
  std::array<double, 6> terms;
  for (std::size_t s = 0; s < triangles.size(); ++s) {
    const auto& t = triangles[s];
    if (!triangle_terms(x, y, t, terms)) {
      ++op.degenerate_simplices;
      continue;
    }
    for (int k = 0; k < 3; ++k) {  // corner k, opposite edge (k+1, k+2)
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      op.weight[indexed ? entries[s][2 * k] : entry(op, t[i], t[j])] += terms[k];
      op.weight[indexed ? entries[s][2 * k + 1] : entry(op, t[j], t[i])] += terms[k];
    }
    for (int k = 0; k < 3; ++k) op.volume[t[k]] += terms[3 + k];
  }
  // Negative edge sums are clamped (each edge is stored twice, once per row).
  int clamped = 0;
  for (double& w : op.weight)
    if (w < 0) {
      w = 0;
      ++clamped;
    }
  op.clamped_edges = clamped / 2;
  guard_volumes(op);
}

void update_operator_2d(std::span<const double> x, std::span<const double> y,
                        std::span<const std::array<std::int32_t, 3>> triangles,
                        std::span<const std::int32_t> triangle_start, std::span<const std::int32_t> cell_triangles,
                        std::span<const std::array<std::int32_t, 2>> places, Operator& op,
                        OperatorScratch2& scratch, ChunkRunner* runner) {
  const std::size_t n = static_cast<std::size_t>(op.cells);
  const std::size_t cell_chunks = simplex_pass(op, triangles.size(), scratch.triangle, scratch.counts, runner,
                                               [&](std::size_t t, std::array<double, 6>& out) {
                                                 return triangle_terms(x, y, triangles[t], out);
                                               });
  // Cell i at corner a of triangle t holds the edges (t[a], t[a+1]), opposite corner a+2, and
  // (t[a], t[a+2]), opposite corner a+1, at its incidence's two places.
  // A degenerate triangle adds zeros, as the serial update skips it: x + 0 = x.
  for_chunks(runner, cell_chunks, [&](std::size_t c) {
    const ChunkRange r = chunk_range(c, n);
    int clamped = 0, nonpositive = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      for (std::int32_t e = op.row_start[i]; e < op.row_start[i + 1]; ++e) op.weight[static_cast<std::size_t>(e)] = 0;
      double volume = 0;
      for (std::int32_t q = triangle_start[i]; q < triangle_start[i + 1]; ++q) {
        const auto item = static_cast<std::size_t>(cell_triangles[static_cast<std::size_t>(q)]);
        const std::size_t t = item / 3, a = item % 3;
        const std::array<double, 6>& terms = scratch.triangle[t];
        const std::size_t next = (a + 1) % 3, last = (a + 2) % 3;
        const std::array<std::int32_t, 2>& place = places[static_cast<std::size_t>(q)];
        op.weight[static_cast<std::size_t>(place[0])] += terms[last];
        op.weight[static_cast<std::size_t>(place[1])] += terms[next];
        volume += terms[3 + a];
      }
      op.volume[i] = volume;
      nonpositive += !(volume > 0);
      for (std::int32_t e = op.row_start[i]; e < op.row_start[i + 1]; ++e)
        if (op.weight[static_cast<std::size_t>(e)] < 0) {
          op.weight[static_cast<std::size_t>(e)] = 0;
          ++clamped;
        }
    }
    scratch.counts[c][1] = clamped;
    scratch.counts[c][2] = nonpositive;
  });
  settle_counts(op, scratch.counts);
}

Operator build_operator_2d(std::span<const double> x, std::span<const double> y,
                           std::span<const std::array<std::int32_t, 3>> triangles) {
  // The CSR of the triangles' edges (weights 0), then the geometry.
  Operator op;
  op.cells = static_cast<int>(x.size());
  std::vector<EdgeWeight> contributions;
  contributions.reserve(3 * triangles.size());
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) contributions.push_back(edge(t[k], t[(k + 1) % 3], 0.0));
  assemble(contributions, op);
  update_operator_2d(x, y, triangles, op);
  return op;
}

namespace {

// Tetrahedron t's six pair weights −(a_i·a_j)/(9 vol) (pairs 01 02 03 12 13 23) and a quarter of
// its volume, a[k] the area vector of the face opposite k (half the cross product); only
// products a_i·a_j enter, so a consistent (inward or outward) choice is all that matters. With
// u_k = p_k − p_0, the normals n_1 = u_2×u_3, n_2 = u_3×u_1, n_3 = u_1×u_2 of the faces opposite
// 1, 2, 3 all point the same way (inward for a positive tetrahedron, outward for a negative one),
// and so does n_0 = −(n_1 + n_2 + n_3), the face opposite 0 (the four area vectors sum to zero):
// a_i·a_j = n_i·n_j / 4 either way, and the weight is −(n_i·n_j) / (6 · 6vol) with |6vol| = |u_1·n_1|.
// A degenerate tetrahedron gives zeros (and false).
bool tet_weights(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                 const std::array<std::int32_t, 4>& t, std::array<double, 7>& out) {
  double u[4][3];
  for (int k = 1; k < 4; ++k) {
    u[k][0] = x[t[k]] - x[t[0]];
    u[k][1] = y[t[k]] - y[t[0]];
    u[k][2] = z[t[k]] - z[t[0]];
  }
  const auto cross = [](const double* a, const double* b, double* c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
  };
  double n[4][3];
  cross(u[2], u[3], n[1]);
  cross(u[3], u[1], n[2]);
  cross(u[1], u[2], n[3]);
  for (int d = 0; d < 3; ++d) n[0][d] = -(n[1][d] + n[2][d] + n[3][d]);
  const double six_vol = std::abs(u[1][0] * n[1][0] + u[1][1] * n[1][1] + u[1][2] * n[1][2]);
  if (!(six_vol > 0)) {
    out.fill(0.0);
    return false;
  }
  const double factor = -1 / (6 * six_vol);
  const auto dot = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  out[0] = factor * dot(n[0], n[1]);
  out[1] = factor * dot(n[0], n[2]);
  out[2] = factor * dot(n[0], n[3]);
  out[3] = factor * dot(n[1], n[2]);
  out[4] = factor * dot(n[1], n[3]);
  out[5] = factor * dot(n[2], n[3]);
  out[6] = six_vol / 24;
  return true;
}

// Per corner the indices of its pairs with the other three (kOtherCorners' order) in the order
// 01 02 03 12 13 23.
constexpr int kPairs[4][3] = {{0, 1, 2}, {0, 3, 4}, {1, 3, 5}, {2, 4, 5}};

// update_operator_3d's row pass as visits (see OperatorScratch3::lists): chunk c zeroes its rows,
// then for each of its tetrahedra in increasing order computes the weights and adds them to the
// rows and volumes of its corners in the chunk, then clamps its rows. Row i gets the terms of its
// tetrahedra in increasing order, as the gather adds them. A degenerate tetrahedron is counted
// by the chunk of its first corner.
void visit_operator_3d(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                       std::span<const std::array<std::int32_t, 4>> tetrahedra, std::span<const std::int32_t> tet_start,
                       std::span<const std::int32_t> cell_tets, Operator& op, OperatorScratch3& scratch,
                       ChunkRunner* runner, std::span<const RowOffsets> offsets, std::uint64_t lists) {
  const std::size_t n = static_cast<std::size_t>(op.cells);
  if (scratch.lists != lists || scratch.corner_places.size() != 4 * tetrahedra.size()) {
    chunk_lists<4>(runner, tetrahedra, n, kVisitChunkCells, scratch.list_counts, scratch.chunk_start, scratch.chunk_tets);
    scratch.corner_places.resize(4 * tetrahedra.size());
    each(runner, n, [&](std::size_t i) {
      for (std::int32_t e = tet_start[i]; e < tet_start[i + 1]; ++e)
        scratch.corner_places[static_cast<std::size_t>(cell_tets[static_cast<std::size_t>(e)])] =
            offsets[static_cast<std::size_t>(e)];
    });
    scratch.lists = lists;
  }
  op.volume.resize(n);
  op.weight.resize(static_cast<std::size_t>(op.row_start[n]));
  const std::size_t chunks = chunk_count(n, kVisitChunkCells);
  scratch.counts.assign(chunks, {0, 0, 0});
  for_chunks(runner, chunks, [&](std::size_t c) {
    const ChunkRange r = chunk_range(c, n, kVisitChunkCells);
    const std::size_t cells = r.end - r.begin;
    for (std::size_t i = r.begin; i < r.end; ++i) op.volume[i] = 0;
    std::fill(op.weight.begin() + op.row_start[r.begin], op.weight.begin() + op.row_start[r.end], 0.0);
    int degenerate = 0, clamped = 0, nonpositive = 0;
    for (std::int32_t j = scratch.chunk_start[c]; j < scratch.chunk_start[c + 1]; ++j) {
      const std::size_t t = static_cast<std::size_t>(scratch.chunk_tets[static_cast<std::size_t>(j)]);
      const std::array<std::int32_t, 4>& tet = tetrahedra[t];
      std::array<double, 7> g;
      if (!tet_weights(x, y, z, tet, g)) degenerate += static_cast<std::size_t>(tet[0]) - r.begin < cells;
      for (int me = 0; me < 4; ++me) {
        const std::size_t i = static_cast<std::size_t>(tet[static_cast<std::size_t>(me)]);
        if (i - r.begin >= cells) continue;  // another chunk's cell (unsigned: also those below)
        double* w = op.weight.data() + op.row_start[i];
        const RowOffsets& place = scratch.corner_places[4 * t + static_cast<std::size_t>(me)];
        op.volume[i] += g[6];
        for (int q = 0; q < 3; ++q) w[place[static_cast<std::size_t>(q)]] += g[static_cast<std::size_t>(kPairs[me][q])];
      }
    }
    for (std::size_t i = r.begin; i < r.end; ++i) nonpositive += !(op.volume[i] > 0);
    for (std::int32_t e = op.row_start[r.begin]; e < op.row_start[r.end]; ++e)
      if (op.weight[static_cast<std::size_t>(e)] < 0) {
        op.weight[static_cast<std::size_t>(e)] = 0;
        ++clamped;
      }
    scratch.counts[c] = {degenerate, clamped, nonpositive};
  });
  settle_counts(op, scratch.counts);
}

}  // namespace

void update_operator_3d(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                        std::span<const std::array<std::int32_t, 4>> tetrahedra,
                        std::span<const std::int32_t> tet_start, std::span<const std::int32_t> cell_tets,
                        Operator& op, OperatorScratch3& scratch, ChunkRunner* runner,
                        std::span<const RowOffsets> offsets, std::uint64_t lists) {
  const std::size_t n = static_cast<std::size_t>(op.cells);
  const bool placed = offsets.size() == cell_tets.size() && !cell_tets.empty();
  // The visits' lists cost about two thirds of a whole update to build (~17 of ~30 ms at 10^5
  // cells, 1 thread): they are built at the second call for the same lists, so that connectivity
  // changing every step (a settling mesh's flips) keeps the gather.
  if (placed && lists != 0 && (lists == scratch.lists || lists == scratch.seen)) {
    visit_operator_3d(x, y, z, tetrahedra, tet_start, cell_tets, op, scratch, runner, offsets, lists);
    return;
  }
  scratch.seen = lists;
  const std::size_t cell_chunks = simplex_pass(op, tetrahedra.size(), scratch.tet, scratch.counts, runner,
                                               [&](std::size_t t, std::array<double, 7>& out) {
                                                 return tet_weights(x, y, z, tetrahedra[t], out);
                                               });
  // Row i: the weight of (i, j) is the sum over the tetrahedra holding both, in increasing
  // order — the same terms in the same order as row j's (j, i).
  for_chunks(runner, cell_chunks, [&](std::size_t c) {
    // (Without offsets) at[j]: the position of column j in the current row (set for the row's
    // columns, the only ones read; stale elsewhere).
    thread_local std::vector<std::int32_t> position;
    if (!placed && position.size() < n) position.resize(n);
    std::int32_t* at = position.data();
    const ChunkRange r = chunk_range(c, n);
    int clamped = 0, nonpositive = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const std::int32_t row = op.row_start[i], row_end = op.row_start[i + 1];
      const std::int32_t* cols = op.neighbour.data() + row;
      double* w = op.weight.data() + row;
      const std::int32_t len = row_end - row;
      std::fill(w, w + len, 0.0);
      double volume = 0;
      if (placed) {
        for (std::int32_t e = tet_start[i]; e < tet_start[i + 1]; ++e) {
          const std::int32_t item = cell_tets[static_cast<std::size_t>(e)];
          const std::array<double, 7>& g = scratch.tet[static_cast<std::size_t>(item / 4)];
          const RowOffsets& place = offsets[static_cast<std::size_t>(e)];
          const int me = item % 4;
          volume += g[6];
          for (int q = 0; q < 3; ++q) w[place[static_cast<std::size_t>(q)]] += g[static_cast<std::size_t>(kPairs[me][q])];
        }
      } else {
        for (std::int32_t e = 0; e < len; ++e) at[cols[e]] = e;
        for (std::int32_t e = tet_start[i]; e < tet_start[i + 1]; ++e) {
          const std::int32_t item = cell_tets[static_cast<std::size_t>(e)];
          const std::size_t t = static_cast<std::size_t>(item / 4);
          const int me = item % 4;
          const std::array<double, 7>& g = scratch.tet[t];
          volume += g[6];
          // The other corners in increasing order, from a table: no branch on the corner (which
          // is as good as random; measured in one process, 38 -> 33 ms on the 10^5 sphere).
          for (int q = 0; q < 3; ++q) {
            const std::int32_t j = tetrahedra[t][static_cast<std::size_t>(kOtherCorners[me][q])];
            w[at[j]] += g[static_cast<std::size_t>(kPairs[me][q])];
          }
        }
      }
      op.volume[i] = volume;
      nonpositive += !(volume > 0);
      for (std::int32_t e = 0; e < len; ++e)
        if (w[e] < 0) {
          w[e] = 0;
          ++clamped;
        }
    }
    scratch.counts[c][1] = clamped;
    scratch.counts[c][2] = nonpositive;
  });
  settle_counts(op, scratch.counts);
}

Operator build_operator_3d(std::span<const double> x, std::span<const double> y,
                           std::span<const double> z,
                           std::span<const std::array<std::int32_t, 4>> tetrahedra) {
  // The CSR of the tetrahedra's edges (weights 0), each cell's incidence, then the geometry.
  Operator op;
  op.cells = static_cast<int>(x.size());
  std::vector<EdgeWeight> contributions;
  contributions.reserve(6 * tetrahedra.size());
  std::vector<std::int32_t> tet_start(x.size() + 1, 0);
  for (const auto& t : tetrahedra)
    for (int i = 0; i < 4; ++i) {
      ++tet_start[static_cast<std::size_t>(t[i]) + 1];
      for (int j = i + 1; j < 4; ++j) contributions.push_back(edge(t[i], t[j], 0.0));
    }
  assemble(contributions, op);
  std::partial_sum(tet_start.begin(), tet_start.end(), tet_start.begin());
  std::vector<std::int32_t> cell_tets(static_cast<std::size_t>(tet_start.back()));
  std::vector<std::int32_t> fill(tet_start.begin(), tet_start.end() - 1);
  for (std::size_t t = 0; t < tetrahedra.size(); ++t)
    for (int k = 0; k < 4; ++k)
      cell_tets[static_cast<std::size_t>(fill[static_cast<std::size_t>(tetrahedra[t][k])]++)] =
          static_cast<std::int32_t>(4 * t + static_cast<std::size_t>(k));
  OperatorScratch3 scratch;
  update_operator_3d(x, y, z, tetrahedra, tet_start, cell_tets, op, scratch);
  return op;
}

}  // namespace sds::diffusion
