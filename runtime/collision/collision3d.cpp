// 3D collision detection (Teschner et al. 2003 spatial hashing of cells against tetrahedra)
// and penetration-depth response (Heidelberger et al. 2004); see collision3d.h.
#include "collision/collision3d.h"
#include "collision/table_size.h"

#include "surface/surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sds::collision {

namespace {

using Vec = std::array<double, 3>;

// Grid coordinates must fit an int32 (the hash works in 32 bits); beyond this a cell is not
// hashed and tetrahedra reaching there are not tested (a numerically exploded organism).
constexpr double kGridLimit = 1e9;
constexpr std::int32_t kUnhashed = std::numeric_limits<std::int32_t>::min();

inline Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec at(const Mesh3& m, std::int32_t v) { return {m.x[v], m.y[v], m.z[v]}; }

// Möller–Trumbore: segment p + s (q − p), s in [0, 1], against triangle abc; the parameter s.
inline bool segment_triangle(const Vec& p, const Vec& q, const Vec& a, const Vec& b, const Vec& c, double& s) {
  const Vec d = sub(q, p), e1 = sub(b, a), e2 = sub(c, a);
  const Vec pv = cross(d, e2);
  const double det = dot(e1, pv);
  if (!(std::abs(det) > 1e-300)) return false;
  const double inv = 1 / det;
  const Vec tv = sub(p, a);
  const double u = dot(tv, pv) * inv;
  if (u < 0 || u > 1) return false;
  const Vec qv = cross(tv, e1);
  const double w = dot(d, qv) * inv;
  if (w < 0 || u + w > 1) return false;
  s = dot(e2, qv) * inv;
  return s >= 0 && s <= 1;
}

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).
Vec closest_on_triangle(const Vec& p, const Vec& a, const Vec& b, const Vec& c) {
  const Vec ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    return {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]};
  }
  const Vec cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    return {a[0] + t * ac[0], a[1] + t * ac[1], a[2] + t * ac[2]};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b[0] + t * (c[0] - b[0]), b[1] + t * (c[1] - b[1]), b[2] + t * (c[2] - b[2])};
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w};
}

// How far a point with barycentric coordinates w in tetrahedron t must move along unit
// direction r to leave it: λ_k falls at rate −r·∇λ_k, ∇λ_k = ∇_{p_k}vol / vol.
double exit_distance(const Mesh3& mesh, const std::array<std::int32_t, 4>& t, const std::array<double, 4>& w,
                     const Vec& r) {
  const Vec p0 = at(mesh, t[0]);
  const Vec b = sub(at(mesh, t[1]), p0), c = sub(at(mesh, t[2]), p0), d = sub(at(mesh, t[3]), p0);
  const Vec g1 = cross(c, d), g2 = cross(d, b), g3 = cross(b, c);
  const double volume = dot(b, g1);
  if (volume == 0) return 0;
  const Vec g0{-(g1[0] + g2[0] + g3[0]), -(g1[1] + g2[1] + g3[1]), -(g1[2] + g2[2] + g3[2])};
  const Vec* g[4] = {&g0, &g1, &g2, &g3};
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const double rate = dot(r, *g[k]) / volume;
    if (rate < 0) best = std::min(best, std::max(0.0, w[k]) / -rate);
  }
  return std::isfinite(best) ? best : 0.0;
}

std::array<std::int32_t, 4> sorted_corners(std::array<std::int32_t, 4> t) {
  std::sort(t.begin(), t.end());
  return t;
}

}  // namespace

bool in_tetrahedron(const Vec& p, const std::array<Vec, 4>& t, std::array<double, 4>& weights) {
  const Vec b = sub(t[1], t[0]), c = sub(t[2], t[0]), d = sub(t[3], t[0]), q = sub(p, t[0]);
  const Vec cd = cross(c, d);
  const double volume = dot(b, cd);
  if (volume == 0 || !std::isfinite(volume)) return false;
  const double v1 = dot(q, cd), v2 = dot(b, cross(q, d)), v3 = dot(b, cross(c, q));
  const double v0 = volume - v1 - v2 - v3;
  // Written so that a NaN coordinate is outside.
  const bool inside = volume > 0 ? (v0 >= 0 && v1 >= 0 && v2 >= 0 && v3 >= 0) : (v0 <= 0 && v1 <= 0 && v2 <= 0 && v3 <= 0);
  if (!inside) return false;
  const double inv = 1 / volume;
  weights = {v0 * inv, v1 * inv, v2 * inv, v3 * inv};
  return true;
}

void Detector3::build_connectivity(const Mesh3& mesh) {
  const std::size_t n = mesh.x.size();
  if (mesh.nbr_offset.size() == n + 1) {
    nbr_offset_ = mesh.nbr_offset;
    nbr_list_ = mesh.nbr_list;
    return;
  }
  own_offset_.assign(n + 1, 0);
  for (const auto& t : mesh.tets)
    for (std::int32_t v : t) own_offset_[v + 1] += 3;
  for (std::size_t i = 0; i < n; ++i) own_offset_[i + 1] += own_offset_[i];
  own_list_.resize(own_offset_[n]);
  nbr_cursor_.assign(own_offset_.begin(), own_offset_.end() - 1);
  for (const auto& t : mesh.tets)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (a != b) own_list_[nbr_cursor_[t[a]]++] = t[b];
  // Sort and deduplicate each list, compacting in place (lists only move towards the front).
  std::int32_t out = 0;
  for (std::size_t v = 0; v < n; ++v) {
    auto first = own_list_.begin() + own_offset_[v], last = own_list_.begin() + own_offset_[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    const std::int32_t count = static_cast<std::int32_t>(last - first);
    std::copy(first, last, own_list_.begin() + out);
    own_offset_[v] = out;
    out += count;
  }
  own_offset_[n] = out;
  nbr_offset_ = own_offset_;
  nbr_list_ = std::span<const std::int32_t>(own_list_.data(), static_cast<std::size_t>(out));
}

bool Detector3::adjacent(std::int32_t v, const std::array<std::int32_t, 4>& t, Adjacency adjacency) const {
  if (t[0] == v || t[1] == v || t[2] == v || t[3] == v) return true;
  if (adjacency == Adjacency::incident) return false;
  const auto first = nbr_list_.begin() + nbr_offset_[v], last = nbr_list_.begin() + nbr_offset_[v + 1];
  for (std::int32_t u : t)
    if (std::binary_search(first, last, u)) return true;
  return false;
}

bool Detector3::adjacent_triangle(std::int32_t v, const std::array<std::int32_t, 3>& f) const {
  if (f[0] == v || f[1] == v || f[2] == v) return true;
  const auto first = nbr_list_.begin() + nbr_offset_[v], last = nbr_list_.begin() + nbr_offset_[v + 1];
  for (std::int32_t u : f)
    if (std::binary_search(first, last, u)) return true;
  return false;
}

// Dense grid: near_tested_[g] = whether a tested cell lies in the 3 × 3 × 3 block of grid cells
// around g (clipped to the grid), from the buckets' counts: the occupancy dilated by one cell
// along x, then y, then z.
void Detector3::mark_near_tested() {
  const std::size_t cells = table_size_;
  near_tested_.resize(cells);
  scratch_near_.resize(cells);
  for (std::size_t g = 0; g < cells; ++g) near_tested_[g] = bucket_offset_[g + 1] != bucket_offset_[g];
  // One pass: out[g] = in[g − stride] | in[g] | in[g + stride] where those lie within the
  // axis of that stride (extent cells along it, in blocks of extent · stride cells).
  auto dilate = [&](const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out, std::size_t stride,
                    std::size_t extent) {
    const std::size_t block = stride * extent;
    for (std::size_t b = 0; b < cells; b += block)
      for (std::size_t a = 0; a < extent; ++a)
        for (std::size_t r = 0; r < stride; ++r) {
          const std::size_t g = b + a * stride + r;
          std::uint8_t v = in[g];
          if (a > 0) v |= in[g - stride];
          if (a + 1 < extent) v |= in[g + stride];
          out[g] = v;
        }
  };
  const std::size_t nx = static_cast<std::size_t>(gx_), ny = static_cast<std::size_t>(gy_),
                    nz = static_cast<std::size_t>(gz_);
  dilate(near_tested_, scratch_near_, 1, nx);
  dilate(scratch_near_, near_tested_, nx, ny);
  dilate(near_tested_, scratch_near_, nx * ny, nz);
  near_tested_.swap(scratch_near_);
}

void Detector3::build_hash(const Mesh3& mesh, const Params3& params) {
  const std::size_t n = mesh.x.size();
  // Cell size: the root-mean-square edge length of the tetrahedra, from at most ~4096 of them
  // evenly spread (the cell size only affects the speed, never the contacts).
  const std::size_t stride = std::max<std::size_t>(1, mesh.tets.size() / 4096);
  double total = 0;
  std::size_t sampled = 0;
  for (std::size_t ti = 0; ti < mesh.tets.size(); ti += stride) {
    const auto& t = mesh.tets[ti];
    const Vec a = at(mesh, t[0]), b = at(mesh, t[1]), c = at(mesh, t[2]), d = at(mesh, t[3]);
    const Vec e[6] = {sub(b, a), sub(c, a), sub(d, a), sub(c, b), sub(d, b), sub(d, c)};
    double sum = 0;
    for (const Vec& x : e) sum += dot(x, x);
    if (std::isfinite(sum)) total += sum, ++sampled;
  }
  h_ = sampled ? params.cell_factor * std::sqrt(total / (6.0 * static_cast<double>(sampled))) : 0;
  hashed_ = h_ > 0 && std::isfinite(h_);
  if (!hashed_) return;
  inv_h_ = 1 / h_;
  stats_.cell_size = h_;
  cell_.resize(n);
  const double limit = kGridLimit;
  auto grid = [this, limit](double c, std::int32_t& g) {  // floor(c / h) without libm
    const double q = c * inv_h_;
    if (!(std::abs(q) < limit)) return false;
    const std::int32_t f = static_cast<std::int32_t>(q);
    g = f - (static_cast<double>(f) > q);
    return true;
  };
  std::int32_t lo[3] = {std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max(),
                        std::numeric_limits<std::int32_t>::max()};
  std::int32_t hi[3] = {kUnhashed, kUnhashed, kUnhashed};
  for (std::size_t v = 0; v < n; ++v) {
    if (!grid(mesh.x[v], cell_[v].i) || !grid(mesh.y[v], cell_[v].j) || !grid(mesh.z[v], cell_[v].k)) {
      cell_[v].i = kUnhashed;
      continue;
    }
    lo[0] = std::min(lo[0], cell_[v].i), hi[0] = std::max(hi[0], cell_[v].i);
    lo[1] = std::min(lo[1], cell_[v].j), hi[1] = std::max(hi[1], cell_[v].j);
    lo[2] = std::min(lo[2], cell_[v].k), hi[2] = std::max(hi[2], cell_[v].k);
  }
  // A compact organism gets a dense grid (no hash collisions to reject, and the cells of one
  // grid row are consecutive buckets); a sprawling one the hash table, whose size follows the
  // cells and not the extent.
  const double extent = hi[0] < lo[0] ? 0
                                      : (double(hi[0]) - lo[0] + 1) * (double(hi[1]) - lo[1] + 1) * (double(hi[2]) - lo[2] + 1);
  dense_ = params.dense_grid_limit > 0 && extent > 0 && extent <= params.dense_grid_limit * static_cast<double>(n) + 4096;
  if (dense_) {
    g0_ = {lo[0], lo[1], lo[2]};
    gx_ = hi[0] - lo[0] + 1, gy_ = hi[1] - lo[1] + 1, gz_ = hi[2] - lo[2] + 1;
    table_size_ = static_cast<std::size_t>(extent);
  } else {
    table_size_ = hash_table_size(n);
  }
  stats_.table_size = table_size_;
  stats_.dense = dense_;
  bucket_offset_.assign(table_size_ + 1, 0);
  const bool all = mesh.tested.size() != n;
  for (std::size_t v = 0; v < n; ++v)
    if (cell_[v].i != kUnhashed && (all || mesh.tested[v]))
      ++bucket_offset_[bucket_of(cell_[v].i, cell_[v].j, cell_[v].k) + 1];
  for (std::size_t b = 0; b < table_size_; ++b) bucket_offset_[b + 1] += bucket_offset_[b];
  if (dense_) mark_near_tested();
  bucket_items_.resize(bucket_offset_[table_size_]);
  bucket_cursor_.assign(bucket_offset_.begin(), bucket_offset_.end() - 1);
  for (std::size_t v = 0; v < n; ++v) {
    if (cell_[v].i == kUnhashed || !(all || mesh.tested[v])) continue;
    const std::size_t b = static_cast<std::size_t>(bucket_of(cell_[v].i, cell_[v].j, cell_[v].k));
    bucket_items_[bucket_cursor_[b]++] = {cell_[v].i, cell_[v].j,  cell_[v].k, static_cast<std::uint32_t>(v),
                                          mesh.x[v],  mesh.y[v], mesh.z[v]};
  }
}

const std::vector<std::int32_t>& Detector3::find_penetrations(const Mesh3& mesh, const Params3& params) {
  stats_ = {};
  const std::size_t n = mesh.x.size();
  stats_.cells = n;
  stats_.tets = mesh.tets.size();
  inside_tet_.assign(n, -1);
  build_hash(mesh, params);
  if (!hashed_) return inside_tet_;
  // Tetrahedra in fixed chunks: each chunk lists its geometric hits (a cell inside a tetrahedron
  // it is not a corner of); adjacency and the choice among several tetrahedra follow serially,
  // in chunk order, so the result does not depend on the threads.
  const std::size_t chunks = chunk_count(mesh.tets.size());
  if (chunk_hits_.size() < chunks) chunk_hits_.resize(chunks);
  chunk_tests_.assign(chunks, 0);
  for_chunks(runner, chunks, [&](std::size_t chunk) {
    const ChunkRange range = chunk_range(chunk, mesh.tets.size());
    std::vector<std::array<std::uint32_t, 2>>& hits = chunk_hits_[chunk];
    hits.clear();
    std::size_t tests = 0;
    for (std::size_t ti = range.begin; ti < range.end; ++ti) {
      const auto& t = mesh.tets[ti];
      const GridCell c0 = cell_[t[0]], c1 = cell_[t[1]], c2 = cell_[t[2]], c3 = cell_[t[3]];
      if (c0.i == kUnhashed || c1.i == kUnhashed || c2.i == kUnhashed || c3.i == kUnhashed)
        continue;  // a corner beyond the grid (or not a number)
      // The grid range of the box: the corners' own grid cells (already known from hashing).
      const std::int32_t i0 = std::min({c0.i, c1.i, c2.i, c3.i}), i1 = std::max({c0.i, c1.i, c2.i, c3.i});
      const std::int32_t j0 = std::min({c0.j, c1.j, c2.j, c3.j}), j1 = std::max({c0.j, c1.j, c2.j, c3.j});
      const std::int32_t k0 = std::min({c0.k, c1.k, c2.k, c3.k}), k1 = std::max({c0.k, c1.k, c2.k, c3.k});
      const double cells = (double(i1) - i0 + 1) * (double(j1) - j0 + 1) * (double(k1) - k0 + 1);
      const bool stretched = cells > static_cast<double>(n) + 64;  // scan the cells directly
      // In a dense grid, a box of at most 3 grid cells a side lies in the 3 × 3 × 3 block
      // around (i0 + 1, j0 + 1, k0 + 1) (around the last cell of a side where that one is past
      // the grid): when no tested cell is in that block (a tetrahedron away from the surface),
      // the box holds none either, and the tetrahedron is left before its positions are read.
      if (dense_ && i1 - i0 <= 2 && j1 - j0 <= 2 && k1 - k0 <= 2) {
        const std::int32_t ci = std::min<std::int32_t>(i0 + 1, g0_[0] + static_cast<std::int32_t>(gx_) - 1);
        const std::int32_t cj = std::min<std::int32_t>(j0 + 1, g0_[1] + static_cast<std::int32_t>(gy_) - 1);
        const std::int32_t ck = std::min<std::int32_t>(k0 + 1, g0_[2] + static_cast<std::int32_t>(gz_) - 1);
        if (!near_tested_[static_cast<std::size_t>(bucket_of(ci, cj, ck))]) continue;
      }
      const std::array<Vec, 4> p{at(mesh, t[0]), at(mesh, t[1]), at(mesh, t[2]), at(mesh, t[3])};
      Vec lo = p[0], hi = p[0];
      for (int c = 1; c < 4; ++c)
        for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], p[c][d]), hi[d] = std::max(hi[d], p[c][d]);
      // The rare slow path: a candidate inside the box, not a corner.
      auto test_inside = [&](std::uint32_t v, const Vec& q) {
        ++tests;
        std::array<double, 4> w;
        if (in_tetrahedron(q, p, w)) hits.push_back({v, static_cast<std::uint32_t>(ti)});
      };
      // A stretched tetrahedron's candidates (every tested cell, rare): the box, then the corners.
      auto test = [&](std::uint32_t v, const Vec& q) __attribute__((always_inline)) {
        if ((q[0] < lo[0]) | (q[0] > hi[0]) | (q[1] < lo[1]) | (q[1] > hi[1]) | (q[2] < lo[2]) | (q[2] > hi[2])) return;
        const std::int32_t u = static_cast<std::int32_t>(v);
        if ((u == t[0]) | (u == t[1]) | (u == t[2]) | (u == t[3])) return;
        test_inside(v, q);
      };
      if (stretched) {
        for (std::uint32_t v = 0; v < n; ++v)
          if (cell_[v].i != kUnhashed && (mesh.tested.size() != n || mesh.tested[v]))
            test(v, at(mesh, static_cast<std::int32_t>(v)));
        continue;
      }
      // The box test without a branch per candidate: the items inside the box are listed (an
      // index written every time, the count advanced by the test's outcome), then the few listed
      // are tested against the corners and the tetrahedron, in the order of the items.
      constexpr std::uint32_t kListed = 64;
      std::uint32_t listed[kListed];
      std::uint32_t m = 0;
      auto flush = [&] {
        for (std::uint32_t q = 0; q < m; ++q) {
          const Item& item = bucket_items_[listed[q]];
          const std::int32_t u = static_cast<std::int32_t>(item.v);
          if ((u == t[0]) | (u == t[1]) | (u == t[2]) | (u == t[3])) continue;
          test_inside(item.v, {item.x, item.y, item.z});
        }
        m = 0;
      };
      auto in_box = [&](const Item& item) {
        return (item.x >= lo[0]) & (item.x <= hi[0]) & (item.y >= lo[1]) & (item.y <= hi[1]) & (item.z >= lo[2]) &
               (item.z <= hi[2]);
      };
      if (dense_) {  // a row's cells are consecutive buckets: one run of items per row
        for (std::int32_t k = k0; k <= k1; ++k)
          for (std::int32_t j = j0; j <= j1; ++j) {
            const std::int64_t row = bucket_of(i0, j, k);
            const std::uint32_t end = bucket_offset_[row + (i1 - i0) + 1];
            for (std::uint32_t s = bucket_offset_[row]; s < end; ++s) {
              listed[m] = s;
              m += in_box(bucket_items_[s]);
              if (m == kListed) flush();
            }
          }
      } else {  // the hash table: a bucket also holds other grid cells' items
        for (std::int32_t k = k0; k <= k1; ++k)
          for (std::int32_t j = j0; j <= j1; ++j)
            for (std::int32_t i = i0; i <= i1; ++i) {
              const std::size_t b = hash_cell3(i, j, k, table_size_);
              for (std::uint32_t s = bucket_offset_[b]; s < bucket_offset_[b + 1]; ++s) {
                const Item& item = bucket_items_[s];
                listed[m] = s;
                m += (item.i == i) & (item.j == j) & (item.k == k) & in_box(item);
                if (m == kListed) flush();
              }
            }
      }
      flush();
    }
    chunk_tests_[chunk] = tests;
  });
  bool connectivity = false;  // built on the first geometric hit (most calls find none)
  std::size_t tests = 0, penetrating = 0;
  for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
    tests += chunk_tests_[chunk];
    for (const auto& [v, ti] : chunk_hits_[chunk]) {
      const auto& t = mesh.tets[ti];
      if (!connectivity) build_connectivity(mesh), connectivity = true;
      if (adjacent(static_cast<std::int32_t>(v), t, params.adjacency)) continue;
      // Of several, the first by sorted corners: the same whatever the order of the input.
      if (inside_tet_[v] >= 0 && !(sorted_corners(t) < sorted_corners(mesh.tets[inside_tet_[v]]))) continue;
      penetrating += inside_tet_[v] < 0;
      inside_tet_[v] = static_cast<std::int32_t>(ti);
    }
  }
  stats_.candidate_tests = tests;
  stats_.penetrating = penetrating;
  return inside_tet_;
}

void Detector3::build_boundary(const Mesh3& mesh) {
  // Faces in exactly one tetrahedron, oriented away from the opposite corner whatever the
  // tetrahedron's orientation is now. An invalid complex (a face in three tetrahedra) leaves
  // no surface to push against: no contacts.
  boundary_.clear();
  std::string error;
  if (mesh.topology == 0 || mesh.topology != faces_topology_) {
    faces_invalid_ = !surface::boundary_faces(mesh.tets, faces_, face_keys_, error);
    if (faces_invalid_) faces_.clear();
    faces_topology_ = mesh.topology;
  }
  stats_.invalid_mesh = faces_invalid_;
  for (const surface::BoundaryFace& f : faces_) {
    std::array<std::int32_t, 3> tri = f.corners;
    const Vec a = at(mesh, tri[0]);
    const Vec normal = cross(sub(at(mesh, tri[1]), a), sub(at(mesh, tri[2]), a));
    if (dot(normal, sub(at(mesh, f.opposite), a)) > 0) std::swap(tri[1], tri[2]);
    // Smallest corner first (same cycle): crossing tests then round the same way whatever
    // corner order the tetrahedra came in.
    std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
    boundary_.push_back(tri);
  }
  stats_.boundary_triangles = boundary_.size();
  // Hash the boundary triangles into every grid cell their bounding boxes cover.
  const double limit = kGridLimit * h_;
  // Returns false (visiting nothing) for a triangle that is not put in the grid.
  auto for_cells = [&](const std::array<std::int32_t, 3>& tri, auto&& visit) {
    Vec lo = at(mesh, tri[0]), hi = lo;
    for (int c = 1; c < 3; ++c)
      for (int d = 0; d < 3; ++d) {
        const Vec p = at(mesh, tri[c]);
        lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
      }
    for (int d = 0; d < 3; ++d)
      if (!(std::abs(lo[d]) < limit && std::abs(hi[d]) < limit)) return false;
    const std::int32_t i0 = floor_cell(lo[0]), i1 = floor_cell(hi[0]), j0 = floor_cell(lo[1]), j1 = floor_cell(hi[1]);
    const std::int32_t k0 = floor_cell(lo[2]), k1 = floor_cell(hi[2]);
    if ((double(i1) - i0 + 1) * (double(j1) - j0 + 1) * (double(k1) - k0 + 1) > 512) return false;
    for (std::int32_t k = k0; k <= k1; ++k)
      for (std::int32_t j = j0; j <= j1; ++j)
        for (std::int32_t i = i0; i <= i1; ++i)
          if (const std::int64_t b = bucket_of(i, j, k); b >= 0) visit(static_cast<std::size_t>(b));
    return true;
  };
  tri_offset_.assign(table_size_ + 1, 0);
  oversized_.clear();
  for (std::size_t f = 0; f < boundary_.size(); ++f)
    if (!for_cells(boundary_[f], [&](std::size_t b) { ++tri_offset_[b + 1]; }))
      oversized_.push_back(static_cast<std::uint32_t>(f));
  for (std::size_t b = 0; b < table_size_; ++b) tri_offset_[b + 1] += tri_offset_[b];
  tri_items_.resize(tri_offset_[table_size_]);
  tri_cursor_.assign(tri_offset_.begin(), tri_offset_.end() - 1);
  for (std::size_t f = 0; f < boundary_.size(); ++f)
    for_cells(boundary_[f], [&](std::size_t b) { tri_items_[tri_cursor_[b]++] = static_cast<std::uint32_t>(f); });
}

std::int32_t Detector3::first_crossing(const Mesh3& mesh, std::int32_t v, const std::array<double, 3>& p,
                                       const std::array<double, 3>& q, bool exits_only, double& s) const {
  s = std::numeric_limits<double>::infinity();
  std::int32_t best = -1;
  auto consider = [&](std::uint32_t f) {
    const auto& tri = boundary_[f];
    double sp;
    const Vec a = at(mesh, tri[0]), b = at(mesh, tri[1]), c = at(mesh, tri[2]);
    if (!segment_triangle(p, q, a, b, c, sp)) return;
    if (sp > s || (sp == s && static_cast<std::int32_t>(f) > best)) return;
    if (exits_only && dot(cross(sub(b, a), sub(c, a)), sub(q, p)) <= 0) return;
    if (adjacent_triangle(v, tri)) return;
    s = sp, best = static_cast<std::int32_t>(f);
  };
  const double limit = kGridLimit * h_;
  bool on_grid = true;
  for (int d = 0; d < 3; ++d) on_grid = on_grid && std::abs(p[d]) < limit && std::abs(q[d]) < limit;
  if (!on_grid) {  // a cell far away or not a number: no grid cells to visit, test them all
    for (std::uint32_t f = 0; f < boundary_.size(); ++f) consider(f);
    return best;
  }
  const std::int32_t i0 = floor_cell(std::min(p[0], q[0])), i1 = floor_cell(std::max(p[0], q[0]));
  const std::int32_t j0 = floor_cell(std::min(p[1], q[1])), j1 = floor_cell(std::max(p[1], q[1]));
  const std::int32_t k0 = floor_cell(std::min(p[2], q[2])), k1 = floor_cell(std::max(p[2], q[2]));
  if ((double(i1) - i0 + 1) * (double(j1) - j0 + 1) * (double(k1) - k0 + 1) > 512) {
    for (std::uint32_t f = 0; f < boundary_.size(); ++f) consider(f);
    return best;
  }
  // Triangles too big for the grid (or beyond it) are in no bucket: test them every time.
  for (std::uint32_t f : oversized_) consider(f);
  // A triangle may sit in several of the cells visited (and in their hash buckets):
  // `consider` keeps the smallest (s, face), so meeting it twice changes nothing.
  for (std::int32_t k = k0; k <= k1; ++k)
    for (std::int32_t j = j0; j <= j1; ++j)
      for (std::int32_t i = i0; i <= i1; ++i) {
        const std::int64_t b = bucket_of(i, j, k);
        if (b < 0) continue;  // outside the dense grid: no cell, no triangle there
        for (std::uint32_t x = tri_offset_[b]; x < tri_offset_[b + 1]; ++x) consider(tri_items_[x]);
      }
  return best;
}

void Detector3::estimate_depths(const Mesh3& mesh, const Params3& params) {
  (void)params;
  const std::size_t n = mesh.x.size();
  hops_.assign(n, -2);
  depth_.assign(n, 0.0);
  dir_x_.assign(n, 0.0);
  dir_y_.assign(n, 0.0);
  dir_z_.assign(n, 0.0);
  for (std::size_t v = 0; v < n; ++v)
    if (inside_tet_[v] >= 0) hops_[v] = -1;
  // Border cells: their edges to cells outside cross the penetrated surface.
  wave_.clear();
  for (std::size_t vi = 0; vi < n; ++vi) {
    if (hops_[vi] != -1) continue;
    const std::int32_t v = static_cast<std::int32_t>(vi);
    const Vec p = at(mesh, v);
    double wsum = 0, dsum = 0;
    Vec nsum{0, 0, 0};
    for (std::int32_t s = nbr_offset_[v]; s < nbr_offset_[v + 1]; ++s) {
      const std::int32_t u = nbr_list_[s];
      if (inside_tet_[u] >= 0) continue;
      const Vec q = at(mesh, u);
      double best_s;
      const std::int32_t best_f = first_crossing(mesh, v, p, q, false, best_s);
      if (best_f < 0) continue;
      const auto& tri = boundary_[best_f];
      const Vec a = at(mesh, tri[0]);
      Vec nrm = cross(sub(at(mesh, tri[1]), a), sub(at(mesh, tri[2]), a));
      const double len = std::sqrt(dot(nrm, nrm));
      if (!(len > 0)) continue;
      for (double& c : nrm) c /= len;
      const Vec x{p[0] + best_s * (q[0] - p[0]), p[1] + best_s * (q[1] - p[1]), p[2] + best_s * (q[2] - p[2])};
      const Vec px = sub(x, p);
      const double w = 1 / std::max(dot(px, px), 1e-24 * h_ * h_);
      wsum += w;
      dsum += w * dot(px, nrm);
      for (int d = 0; d < 3; ++d) nsum[d] += w * nrm[d];
    }
    const double nlen = std::sqrt(dot(nsum, nsum));
    if (!(wsum > 0) || !(nlen > 1e-12 * wsum)) continue;
    depth_[v] = std::max(0.0, dsum / wsum);
    dir_x_[v] = nsum[0] / nlen, dir_y_[v] = nsum[1] / nlen, dir_z_[v] = nsum[2] / nlen;
    hops_[v] = 0;
    wave_.push_back(v);
  }
  // Propagation, breadth first: a cell of wave k averages the cells known before wave k.
  constexpr std::int32_t kPending = -3;
  for (std::int32_t k = 1; !wave_.empty(); ++k) {
    next_wave_.clear();
    for (std::int32_t v : wave_)
      for (std::int32_t s = nbr_offset_[v]; s < nbr_offset_[v + 1]; ++s) {
        const std::int32_t u = nbr_list_[s];
        if (hops_[u] == -1) hops_[u] = kPending, next_wave_.push_back(u);
      }
    std::sort(next_wave_.begin(), next_wave_.end());
    for (std::int32_t v : next_wave_) {
      const Vec p = at(mesh, v);
      double wsum = 0, dsum = 0;
      Vec nsum{0, 0, 0};
      for (std::int32_t s = nbr_offset_[v]; s < nbr_offset_[v + 1]; ++s) {
        const std::int32_t u = nbr_list_[s];
        if (hops_[u] < 0 || hops_[u] >= k) continue;
        const Vec r{dir_x_[u], dir_y_[u], dir_z_[u]};
        const Vec pu = sub(at(mesh, u), p);
        const double w = 1 / std::max(dot(pu, pu), 1e-24 * h_ * h_);
        wsum += w;
        dsum += w * (dot(pu, r) + depth_[u]);
        for (int d = 0; d < 3; ++d) nsum[d] += w * r[d];
      }
      const double nlen = std::sqrt(dot(nsum, nsum));
      if (!(nlen > 1e-12 * wsum)) {
        hops_[v] = -1;  // left to the closest-triangle fallback
        continue;
      }
      depth_[v] = std::max(0.0, dsum / wsum);
      dir_x_[v] = nsum[0] / nlen, dir_y_[v] = nsum[1] / nlen, dir_z_[v] = nsum[2] / nlen;
      hops_[v] = k;
    }
    wave_.clear();
    for (std::int32_t v : next_wave_)
      if (hops_[v] == k) wave_.push_back(v);
  }
  for (std::size_t v = 0; v < n; ++v)
    if (hops_[v] == -1) closest_boundary_triangle(mesh, static_cast<std::int32_t>(v));
}

void Detector3::closest_boundary_triangle(const Mesh3& mesh, std::int32_t v) {
  ++stats_.closest_triangle_fallbacks;
  const Vec p = at(mesh, v);
  double best = std::numeric_limits<double>::infinity();
  Vec best_q{0, 0, 0};
  std::int32_t best_f = -1;
  for (std::size_t f = 0; f < boundary_.size(); ++f) {
    const auto& tri = boundary_[f];
    const Vec q = closest_on_triangle(p, at(mesh, tri[0]), at(mesh, tri[1]), at(mesh, tri[2]));
    const Vec d = sub(q, p);
    const double d2 = dot(d, d);
    if (!(d2 < best) || adjacent_triangle(v, tri)) continue;
    best = d2, best_q = q, best_f = static_cast<std::int32_t>(f);
  }
  if (best_f < 0) return;  // no non-adjacent surface at all: nothing to push against
  const auto& tri = boundary_[best_f];
  const Vec a = at(mesh, tri[0]);
  Vec dir = cross(sub(at(mesh, tri[1]), a), sub(at(mesh, tri[2]), a));  // the outward normal ...
  const double dist = std::sqrt(best);
  if (dist > 1e-9 * h_) dir = sub(best_q, p);  // ... unless the closest point gives a direction
  const double len = std::sqrt(dot(dir, dir));
  if (!(len > 0)) return;
  depth_[v] = dist;
  dir_x_[v] = dir[0] / len, dir_y_[v] = dir[1] / len, dir_z_[v] = dir[2] / len;
  hops_[v] = -4;  // marks "closest triangle" (reported as hops = -1)
}

const std::vector<Contact3>& Detector3::detect(const Mesh3& mesh, const Params3& params) {
  contacts_.clear();
  find_penetrations(mesh, params);
  if (stats_.penetrating == 0) return contacts_;
  build_boundary(mesh);
  estimate_depths(mesh, params);
  const double margin = params.margin * h_;
  for (std::size_t v = 0; v < mesh.x.size(); ++v) {
    if (inside_tet_[v] < 0 || hops_[v] == -1) continue;
    const auto& t = mesh.tets[inside_tet_[v]];
    Contact3 c;
    c.vertex = static_cast<std::int32_t>(v);
    c.tet = inside_tet_[v];
    c.corners = t;
    if (!in_tetrahedron(at(mesh, c.vertex), {at(mesh, t[0]), at(mesh, t[1]), at(mesh, t[2]), at(mesh, t[3])}, c.weights))
      continue;  // cannot happen: the same test found it
    c.nx = dir_x_[v], c.ny = dir_y_[v], c.nz = dir_z_[v];
    // At least far enough along the direction to leave the penetrated tetrahedron: near an
    // edge of the other part the surface estimate can be ~0 while the cell is still inside.
    // And, when the ray along the direction leaves the other part through its surface within
    // a few estimates, as far as that exit (the estimate averages several faces' planes).
    const double exit = std::max(depth_[v], exit_distance(mesh, t, c.weights, {c.nx, c.ny, c.nz}));
    const Vec p = at(mesh, c.vertex);
    const double reach = 2 * exit + h_;
    const Vec q{p[0] + reach * c.nx, p[1] + reach * c.ny, p[2] + reach * c.nz};
    double s;
    const double through = first_crossing(mesh, c.vertex, p, q, true, s) >= 0 ? s * reach : 0.0;
    c.depth = std::max(exit, through) + margin;
    c.hops = hops_[v] == -4 ? -1 : hops_[v];
    contacts_.push_back(c);
  }
  return contacts_;
}

void apply(std::span<const Contact3> contacts, std::array<std::span<double>, 3> position,
           std::array<std::span<double>, 3> velocity, std::span<const double> mass, const ResponseParams3& params) {
  const std::size_t n = position[0].size();
  const bool velocities = velocity[0].size() == n && velocity[1].size() == n && velocity[2].size() == n;
  auto w = [&](std::int32_t i) { return mass.size() == n ? 1.0 / mass[i] : 1.0; };
  for (const Contact3& c : contacts) {
    const Vec nrm{c.nx, c.ny, c.nz};
    const double wv = w(c.vertex);
    std::array<double, 4> wk;
    double denom = wv;
    for (int k = 0; k < 4; ++k) wk[k] = w(c.corners[k]), denom += c.weights[k] * c.weights[k] * wk[k];
    if (!(denom > 0)) continue;
    // Position: raise (v − p)·n by depth·stiffness, p = Σ weights·corners; the impulses
    // wv·λ and −weight·w·λ (times masses) sum to λ(1 − Σ weights) = 0.
    const double lambda = params.stiffness * c.depth / denom;
    for (int d = 0; d < 3; ++d) {
      position[d][c.vertex] += wv * lambda * nrm[d];
      for (int k = 0; k < 4; ++k) position[d][c.corners[k]] -= c.weights[k] * wk[k] * lambda * nrm[d];
    }
    if (!velocities) continue;
    double vn = 0;  // relative normal velocity of the vertex against the point p
    for (int d = 0; d < 3; ++d) {
      double rv = velocity[d][c.vertex];
      for (int k = 0; k < 4; ++k) rv -= c.weights[k] * velocity[d][c.corners[k]];
      vn += rv * nrm[d];
    }
    if (vn >= 0) continue;
    const double j = -params.velocity_damping * vn / denom;
    for (int d = 0; d < 3; ++d) {
      velocity[d][c.vertex] += wv * j * nrm[d];
      for (int k = 0; k < 4; ++k) velocity[d][c.corners[k]] -= c.weights[k] * wk[k] * j * nrm[d];
    }
  }
}

int resolve(Detector3& detector, const Mesh3& mesh, std::array<std::span<double>, 3> position,
            std::array<std::span<double>, 3> velocity, std::span<const double> mass, const Params3& params,
            const ResponseParams3& response, int max_iterations) {
  Mesh3 m = mesh;
  m.x = position[0], m.y = position[1], m.z = position[2];
  int iterations = 0;
  for (int it = 0; it < max_iterations; ++it) {
    const auto& contacts = detector.detect(m, params);
    if (contacts.empty()) break;
    ++iterations;
    apply(contacts, position, velocity, mass, response);
  }
  return iterations;
}

}  // namespace sds::collision
