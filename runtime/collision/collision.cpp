// Collision detection (Teschner et al. 2003 spatial hashing) and penetration-depth response
// (Heidelberger et al. 2004, simplified for 2D); see collision.h.
#include "collision/collision.h"
#include "collision/table_size.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sds::collision {

namespace {

constexpr std::int64_t kNoCell = std::numeric_limits<std::int64_t>::min();

// Closest point of segment ab to p: parameter t in [0, 1] and the squared distance.
inline double segment_closest(double px, double py, double ax, double ay, double bx, double by, double& t) {
  const double ex = bx - ax, ey = by - ay;
  const double len2 = ex * ex + ey * ey;
  t = len2 > 0 ? ((px - ax) * ex + (py - ay) * ey) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = ax + t * ex - px, dy = ay + t * ey - py;
  return dx * dx + dy * dy;
}

// p inside or on triangle abc (either orientation; degenerate triangles contain nothing).
inline bool in_triangle(double px, double py, double ax, double ay, double bx, double by, double cx, double cy) {
  const double d1 = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  const double d2 = (cx - bx) * (py - by) - (cy - by) * (px - bx);
  const double d3 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx);
  const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  if (area > 0) return d1 >= 0 && d2 >= 0 && d3 >= 0;
  if (area < 0) return d1 <= 0 && d2 <= 0 && d3 <= 0;
  return false;
}

// Lexicographic (distance, a, b): the closest edge, ties broken by the edge's vertices, so the
// choice does not depend on the order edges are met in.
inline bool better(double d, const std::array<std::int32_t, 2>& e, double best_d, std::int32_t best_e,
                   const std::vector<std::array<std::int32_t, 2>>& edges) {
  if (d != best_d) return d < best_d;
  if (best_e < 0) return true;
  return e < edges[best_e];
}

}  // namespace

bool Detector::adjacent_or_self(std::int32_t v, std::int32_t u) const {
  if (u == v) return true;
  for (std::int32_t k = tri_offset_[v]; k < tri_offset_[v + 1]; ++k) {
    // tri_list_ holds the incident triangle's three vertices, packed.
    const std::int32_t* t = &tri_list_[3 * std::size_t(k)];
    if (t[0] == u || t[1] == u || t[2] == u) return true;
  }
  return false;
}

const std::vector<Contact>& Detector::detect(const Mesh& mesh, const Params& params) {
  contacts_.clear();
  stats_ = {};
  const std::size_t n = mesh.x.size();
  const std::size_t nt = mesh.triangles.size();
  auto valid = [n](std::int32_t v) { return v >= 0 && static_cast<std::size_t>(v) < n; };

  // --- connectivity: incident triangles (their vertices packed, for adjacency tests); kept
  // while the caller says the topology is the one of the previous call ---
  const bool same_topology = mesh.topology_version != 0 && mesh.topology_version == topology_version_ &&
                             tri_offset_.size() == n + 1 && tri_triangles_ == nt;
  topology_version_ = mesh.topology_version;
  tri_triangles_ = nt;
  if (!same_topology) {
    tri_offset_.assign(n + 1, 0);
    for (const auto& t : mesh.triangles)
      for (std::int32_t v : t)
        if (valid(v)) ++tri_offset_[v + 1];
    for (std::size_t i = 0; i < n; ++i) tri_offset_[i + 1] += tri_offset_[i];
    tri_list_.resize(3 * std::size_t(tri_offset_[n]));
    bucket_cursor_.assign(tri_offset_.begin(), tri_offset_.end() - 1);
    for (const auto& t : mesh.triangles)
      for (std::int32_t v : t)
        if (valid(v)) {
          std::int32_t* slot = &tri_list_[3 * std::size_t(bucket_cursor_[v]++)];
          slot[0] = t[0], slot[1] = t[1], slot[2] = t[2];
        }
  }

  // --- boundary edges (normalised), their triangles' third vertices, tolerances, cell size ---
  // The per-vertex arrays are sized for every cell but only the boundary vertices' entries are
  // written and read (each set below before it is read): no pass over all cells.
  edges_.clear();
  edge_third_.clear();
  boundary_vertices_.clear();
  double total_len = 0;
  for (const auto& e : mesh.boundary_edges) {
    if (!valid(e[0]) || !valid(e[1]) || e[0] == e[1]) continue;
    const std::array<std::int32_t, 2> ne{std::min(e[0], e[1]), std::max(e[0], e[1])};
    edges_.push_back(ne);
    std::int32_t third = -1;
    for (std::int32_t k = tri_offset_[ne[0]]; k < tri_offset_[ne[0] + 1] && third < 0; ++k) {
      const std::int32_t* t = &tri_list_[3 * std::size_t(k)];
      if (t[0] == ne[1] || t[1] == ne[1] || t[2] == ne[1])
        for (int q = 0; q < 3; ++q)
          if (t[q] != ne[0] && t[q] != ne[1]) third = t[q];
    }
    edge_third_.push_back(third);
    boundary_vertices_.push_back(ne[0]);
    boundary_vertices_.push_back(ne[1]);
    total_len += std::hypot(mesh.x[ne[1]] - mesh.x[ne[0]], mesh.y[ne[1]] - mesh.y[ne[0]]);
  }
  if (edges_.empty()) return contacts_;
  // In increasing order, each once: every loop over them below is in vertex order.
  std::sort(boundary_vertices_.begin(), boundary_vertices_.end());
  boundary_vertices_.erase(std::unique(boundary_vertices_.begin(), boundary_vertices_.end()), boundary_vertices_.end());
  const std::span<const std::int32_t> boundary(boundary_vertices_);
  tol_.resize(n);
  double max_tol = 0;
  const std::size_t nb = boundary.size();
  for (const std::int32_t v : boundary) {
    tol_[v] = params.tolerance;
    if (mesh.radius.size() == n) tol_[v] += params.radius_factor * mesh.radius[v];
    max_tol = std::max(max_tol, tol_[v]);
  }
  h_ = params.cell_factor * total_len / static_cast<double>(edges_.size());
  h_ = std::max(h_, max_tol);
  if (!(h_ > 0) || !std::isfinite(h_)) return contacts_;
  stats_.boundary_vertices = nb;
  stats_.cell_size = h_;

  // --- hash the boundary vertices (counting sort into buckets: offsets + items) ---
  table_size_ = hash_table_size(nb);
  stats_.table_size = table_size_;
  cell_i_.resize(n);
  cell_j_.resize(n);
  bucket_offset_.assign(table_size_ + 1, 0);
  inv_h_ = 1 / h_;
  auto cell_of = [this](double c) {  // floor(c / h) without the libm call
    const double q = c * inv_h_;
    const std::int64_t f = static_cast<std::int64_t>(q);
    return f - (static_cast<double>(f) > q);
  };
  const double limit = 1e15 * h_;  // beyond this floor() no longer fits an int64 cell
  for (const std::int32_t v : boundary) {
    cell_i_[v] = cell_j_[v] = kNoCell;
    if (!(std::abs(mesh.x[v]) < limit) || !(std::abs(mesh.y[v]) < limit)) continue;
    cell_i_[v] = cell_of(mesh.x[v]);
    cell_j_[v] = cell_of(mesh.y[v]);
    ++bucket_offset_[hash_cell(cell_i_[v], cell_j_[v], table_size_) + 1];
  }
  for (std::size_t b = 0; b < table_size_; ++b) bucket_offset_[b + 1] += bucket_offset_[b];
  bucket_items_.resize(bucket_offset_[table_size_]);
  bucket_cursor_.assign(bucket_offset_.begin(), bucket_offset_.end() - 1);
  for (const std::int32_t v : boundary)
    if (cell_i_[v] != kNoCell)
      bucket_items_[bucket_cursor_[hash_cell(cell_i_[v], cell_j_[v], table_size_)]++] = {cell_i_[v], cell_j_[v],
                                                                                         static_cast<std::uint32_t>(v)};

  // Visits every hashed boundary vertex in the grid cells of box [x0,x1]×[y0,y1] (each once:
  // a vertex is only taken from the bucket of its own cell, which skips hash collisions).
  // Huge boxes (an exploded triangle) scan the vertices directly instead.
  auto for_vertices_in_box = [&](double x0, double y0, double x1, double y1, auto&& visit) {
    if (!(std::abs(x0) < limit && std::abs(x1) < limit && std::abs(y0) < limit && std::abs(y1) < limit)) return;
    const std::int64_t i0 = cell_of(x0), i1 = cell_of(x1), j0 = cell_of(y0), j1 = cell_of(y1);
    if (static_cast<double>(i1 - i0 + 1) * static_cast<double>(j1 - j0 + 1) > static_cast<double>(4 * n + 64)) {
      for (const std::int32_t v : boundary)
        if (cell_i_[v] != kNoCell && mesh.x[v] >= x0 && mesh.x[v] <= x1 && mesh.y[v] >= y0 && mesh.y[v] <= y1)
          visit(v);
      return;
    }
    for (std::int64_t i = i0; i <= i1; ++i)
      for (std::int64_t j = j0; j <= j1; ++j) {
        const std::size_t b = hash_cell(i, j, table_size_);
        for (std::uint32_t k = bucket_offset_[b]; k < bucket_offset_[b + 1]; ++k) {
          const Item& item = bucket_items_[k];
          if (item.i == i && item.j == j) visit(static_cast<std::int32_t>(item.v));
        }
      }
  };

  // --- triangles: boundary vertices inside a non-adjacent triangle ---
  // In fixed chunks of triangles (on the runner's threads); each chunk lists its hits in
  // triangle order and the chunks are merged in order, so every vertex gets the smallest
  // triangle containing it, whatever the thread count. Most triangles lie inside the organism,
  // away from every boundary vertex: an occupancy bitmap of the grid cells over the boundary
  // vertices' box rejects them before any hashing.
  std::int64_t oi0 = std::numeric_limits<std::int64_t>::max(), oj0 = oi0, oi1 = std::numeric_limits<std::int64_t>::min(), oj1 = oi1;
  for (const Item& item : bucket_items_) {
    oi0 = std::min(oi0, item.i), oi1 = std::max(oi1, item.i);
    oj0 = std::min(oj0, item.j), oj1 = std::max(oj1, item.j);
  }
  const bool bitmap = !bucket_items_.empty() && static_cast<double>(oi1 - oi0 + 1) * static_cast<double>(oj1 - oj0 + 1) <= 1 << 24;
  const std::int64_t ow = bitmap ? oi1 - oi0 + 1 : 0;
  occupied_.assign(bitmap ? static_cast<std::size_t>(ow * (oj1 - oj0 + 1) + 63) / 64 : 0, 0);
  if (bitmap)
    for (const Item& item : bucket_items_) {
      const auto bit = static_cast<std::size_t>((item.j - oj0) * ow + (item.i - oi0));
      occupied_[bit >> 6] |= std::uint64_t(1) << (bit & 63);
    }
  // False when no boundary vertex's grid cell meets cells [i0, i1] x [j0, j1]; a box of more
  // than 64 cells (a stretched triangle) is left to the lookup's own fallback.
  auto may_hold = [&](std::int64_t i0, std::int64_t j0, std::int64_t i1, std::int64_t j1) {
    if (!bitmap) return true;
    i0 = std::max(i0, oi0), i1 = std::min(i1, oi1), j0 = std::max(j0, oj0), j1 = std::min(j1, oj1);
    if (static_cast<double>(i1 - i0 + 1) * static_cast<double>(j1 - j0 + 1) > 64) return true;
    for (std::int64_t j = j0; j <= j1; ++j)
      for (std::int64_t i = i0; i <= i1; ++i) {
        const auto bit = static_cast<std::size_t>((j - oj0) * ow + (i - oi0));
        if (occupied_[bit >> 6] >> (bit & 63) & 1) return true;
      }
    return false;
  };
  // False when box [x0,x1]×[y0,y1] certainly holds no boundary vertex (a box beyond the
  // grid's range is left to the lookup).
  auto box_may_hold = [&](double x0, double y0, double x1, double y1) {
    if (!(std::abs(x0) < limit && std::abs(x1) < limit && std::abs(y0) < limit && std::abs(y1) < limit)) return true;
    return may_hold(cell_of(x0), cell_of(y0), cell_of(x1), cell_of(y1));
  };
  inside_tri_.resize(n);
  for (const std::int32_t v : boundary) inside_tri_[v] = -1;
  // Candidate triangles, kept between calls as a Verlet list keeps neighbours: a triangle
  // whose bounding box, inflated by the skin, meets no boundary vertex's grid cell cannot hold
  // a boundary vertex until some cell has moved half the skin (its box then grew by at most
  // that, and the vertex came at most that closer). So while the topology is the same and
  // no cell has moved half the skin since the list was made, only the listed triangles are
  // tested, with the same hits as testing them all. The list is in increasing triangle order.
  bool reuse = same_topology && skin_ > 0 && skin_x_.size() == n && skin_y_.size() == n;
  if (reuse) {
    const std::size_t cell_chunks = chunk_count(n);
    chunk_moved_.assign(cell_chunks, 0.0);
    for_chunks(runner, cell_chunks, [&](std::size_t chunk) {
      const ChunkRange range = chunk_range(chunk, n);
      double worst = 0;
      for (std::size_t v = range.begin; v < range.end; ++v) {
        const double dx = mesh.x[v] - skin_x_[v], dy = mesh.y[v] - skin_y_[v];
        const double d2 = dx * dx + dy * dy;
        worst = d2 > worst || d2 != d2 ? d2 : worst;  // a NaN wins (and forces a rebuild)
      }
      chunk_moved_[chunk] = worst;
    });
    double worst = 0;
    for (double d2 : chunk_moved_) worst = d2 > worst || d2 != d2 ? d2 : worst;
    reuse = worst <= 0.25 * skin_ * skin_;
  }
  if (!reuse) {
    const double skin = kSkinCells * h_;
    const std::size_t triangle_chunks = chunk_count(nt);
    if (chunk_candidates_.size() < triangle_chunks) chunk_candidates_.resize(triangle_chunks);
    for_chunks(runner, triangle_chunks, [&](std::size_t chunk) {
      const ChunkRange range = chunk_range(chunk, nt);
      std::vector<std::int32_t>& out = chunk_candidates_[chunk];
      out.clear();
      for (std::size_t ti = range.begin; ti < range.end; ++ti) {
        const auto& t = mesh.triangles[ti];
        if (!valid(t[0]) || !valid(t[1]) || !valid(t[2])) continue;
        const double x0 = std::min({mesh.x[t[0]], mesh.x[t[1]], mesh.x[t[2]]}) - skin;
        const double y0 = std::min({mesh.y[t[0]], mesh.y[t[1]], mesh.y[t[2]]}) - skin;
        const double x1 = std::max({mesh.x[t[0]], mesh.x[t[1]], mesh.x[t[2]]}) + skin;
        const double y1 = std::max({mesh.y[t[0]], mesh.y[t[1]], mesh.y[t[2]]}) + skin;
        if (box_may_hold(x0, y0, x1, y1)) out.push_back(static_cast<std::int32_t>(ti));
      }
    });
    candidates_.clear();
    for (std::size_t chunk = 0; chunk < triangle_chunks; ++chunk)
      candidates_.insert(candidates_.end(), chunk_candidates_[chunk].begin(), chunk_candidates_[chunk].end());
    skin_ = 0;
    if (mesh.topology_version != 0) {  // without a version no later call can reuse the list
      skin_x_.assign(mesh.x.begin(), mesh.x.end());
      skin_y_.assign(mesh.y.begin(), mesh.y.end());
      skin_ = skin;
    }
  }
  stats_.candidate_triangles = candidates_.size();
  stats_.reused_candidates = reuse;
  const std::size_t listed = candidates_.size();
  const std::size_t chunks = chunk_count(listed);
  if (chunk_hits_.size() < chunks) chunk_hits_.resize(chunks);
  chunk_tests_.assign(chunks, 0);
  for_chunks(runner, chunks, [&](std::size_t chunk) {
    const ChunkRange range = chunk_range(chunk, listed);
    std::vector<std::array<std::int32_t, 2>>& hits = chunk_hits_[chunk];
    hits.clear();
    std::size_t tests = 0;
    for (std::size_t q = range.begin; q < range.end; ++q) {
      const auto ti = static_cast<std::size_t>(candidates_[q]);
      const auto& t = mesh.triangles[ti];
      const double ax = mesh.x[t[0]], ay = mesh.y[t[0]], bx = mesh.x[t[1]], by = mesh.y[t[1]];
      const double cx = mesh.x[t[2]], cy = mesh.y[t[2]];
      const double x0 = std::min({ax, bx, cx}), y0 = std::min({ay, by, cy});
      const double x1 = std::max({ax, bx, cx}), y1 = std::max({ay, by, cy});
      if (!box_may_hold(x0, y0, x1, y1)) continue;
      for_vertices_in_box(x0, y0, x1, y1, [&](std::int32_t v) {
        ++tests;
        if (!in_triangle(mesh.x[v], mesh.y[v], ax, ay, bx, by, cx, cy)) return;
        if (adjacent_or_self(v, t[0]) || adjacent_or_self(v, t[1]) || adjacent_or_self(v, t[2])) return;
        hits.push_back({v, static_cast<std::int32_t>(ti)});
      });
    }
    chunk_tests_[chunk] = tests;
  });
  std::size_t tests = 0;
  for (std::size_t c = 0; c < chunks; ++c) {
    tests += chunk_tests_[c];
    for (const auto& [v, ti] : chunk_hits_[c])
      if (inside_tri_[v] < 0) inside_tri_[v] = ti;  // triangles go in increasing index
  }

  // --- boundary edges: boundary vertices closer than their tolerance (not inside) ---
  best_d_.resize(n);
  best_e_.resize(n);
  for (const std::int32_t v : boundary) {
    best_d_[v] = std::numeric_limits<double>::infinity();
    best_e_[v] = -1;
  }
  for (std::size_t ei = 0; ei < edges_.size(); ++ei) {
    const auto& e = edges_[ei];
    const double ax = mesh.x[e[0]], ay = mesh.y[e[0]], bx = mesh.x[e[1]], by = mesh.y[e[1]];
    for_vertices_in_box(std::min(ax, bx) - max_tol, std::min(ay, by) - max_tol, std::max(ax, bx) + max_tol,
                        std::max(ay, by) + max_tol, [&](std::int32_t v) {
                          ++tests;
                          if (inside_tri_[v] >= 0) return;
                          double t;
                          const double d = std::sqrt(segment_closest(mesh.x[v], mesh.y[v], ax, ay, bx, by, t));
                          if (!(d < tol_[v]) || !better(d, e, best_d_[v], best_e_[v], edges_)) return;
                          if (adjacent_or_self(v, e[0]) || adjacent_or_self(v, e[1])) return;
                          best_d_[v] = d;
                          best_e_[v] = static_cast<std::int32_t>(ei);
                        });
  }

  // --- penetrating vertices: the closest non-adjacent boundary edge of the penetrated part ---
  bool any_inside = false;
  for (const std::int32_t v : boundary) any_inside = any_inside || inside_tri_[v] >= 0;
  if (any_inside) {
    // Connected components (union-find over triangle edges): a penetrating cell is pushed
    // out of the part it penetrated.
    component_.resize(n);
    for (std::size_t i = 0; i < n; ++i) component_[i] = static_cast<std::int32_t>(i);
    auto find = [this](std::int32_t v) {
      while (component_[v] != v) v = component_[v] = component_[component_[v]];
      return v;
    };
    for (const auto& t : mesh.triangles) {
      if (!valid(t[0]) || !valid(t[1]) || !valid(t[2])) continue;
      for (int k = 1; k < 3; ++k) {
        std::int32_t r0 = find(t[0]), r1 = find(t[k]);
        if (r0 != r1) component_[std::max(r0, r1)] = std::min(r0, r1);
      }
    }
    for (std::size_t i = 0; i < n; ++i) component_[i] = find(static_cast<std::int32_t>(i));
    // Hash the boundary edges into every grid cell their bounding box covers.
    edge_offset_.assign(table_size_ + 1, 0);
    auto for_edge_cells = [&](const std::array<std::int32_t, 2>& e, auto&& visit) {
      const double ax = mesh.x[e[0]], ay = mesh.y[e[0]], bx = mesh.x[e[1]], by = mesh.y[e[1]];
      if (!(std::abs(ax) < limit && std::abs(ay) < limit && std::abs(bx) < limit && std::abs(by) < limit)) return;
      const std::int64_t i0 = cell_of(std::min(ax, bx)), i1 = cell_of(std::max(ax, bx));
      const std::int64_t j0 = cell_of(std::min(ay, by)), j1 = cell_of(std::max(ay, by));
      if ((i1 - i0 + 1) * (j1 - j0 + 1) > 64) return;  // a stretched edge: found by the fallback scan
      for (std::int64_t i = i0; i <= i1; ++i)
        for (std::int64_t j = j0; j <= j1; ++j) visit(hash_cell(i, j, table_size_));
    };
    for (const auto& e : edges_) for_edge_cells(e, [&](std::size_t b) { ++edge_offset_[b + 1]; });
    for (std::size_t b = 0; b < table_size_; ++b) edge_offset_[b + 1] += edge_offset_[b];
    edge_items_.resize(edge_offset_[table_size_]);
    bucket_cursor_.assign(edge_offset_.begin(), edge_offset_.end() - 1);
    for (std::size_t ei = 0; ei < edges_.size(); ++ei)
      for_edge_cells(edges_[ei], [&](std::size_t b) { edge_items_[bucket_cursor_[b]++] = static_cast<std::uint32_t>(ei); });
    for (const std::int32_t v : boundary) {
      if (inside_tri_[v] < 0) continue;
      closest_edge_in_component(mesh, v, component_[mesh.triangles[inside_tri_[v]][0]], params);
    }
  }
  stats_.candidate_tests = tests;

  // --- contacts, in vertex order ---
  for (const std::int32_t v : boundary) {
    if (best_e_[v] < 0) continue;
    const auto& e = edges_[best_e_[v]];
    const double px = mesh.x[v], py = mesh.y[v];
    const double ax = mesh.x[e[0]], ay = mesh.y[e[0]], bx = mesh.x[e[1]], by = mesh.y[e[1]];
    double t;
    const double d = std::sqrt(segment_closest(px, py, ax, ay, bx, by, t));
    const double qx = ax + t * (bx - ax), qy = ay + t * (by - ay);  // closest point
    // Outward normal of the edge: away from its triangle's third vertex.
    double ox = by - ay, oy = -(bx - ax);
    const double olen = std::hypot(ox, oy);
    if (olen > 0) ox /= olen, oy /= olen;
    const std::int32_t c = edge_third_[best_e_[v]];
    if (c >= 0 && (mesh.x[c] - ax) * ox + (mesh.y[c] - ay) * oy > 0) ox = -ox, oy = -oy;
    Contact k;
    k.vertex = v;
    k.a = e[0];
    k.b = e[1];
    k.t = t;
    const bool tiny = !(d > 1e-12 * h_);
    if (inside_tri_[v] >= 0) {
      k.inside = true;
      k.triangle = inside_tri_[v];
      if (tiny || (t > 0 && t < 1)) {
        // The surface normal at the closest point (Heidelberger: depth along the penetrated
        // surface's normal); for an interior closest point this is the direction to it.
        k.nx = ox, k.ny = oy;
        k.depth = std::max(0.0, (qx - px) * ox + (qy - py) * oy) + tol_[v];
      } else {
        k.nx = (qx - px) / d, k.ny = (qy - py) / d;  // out through the nearest corner
        k.depth = d + tol_[v];
      }
    } else {
      if (tiny) k.nx = ox, k.ny = oy;
      else k.nx = (px - qx) / d, k.ny = (py - qy) / d;
      k.depth = tol_[v] - d;
    }
    contacts_.push_back(k);
  }
  return contacts_;
}

void Detector::closest_edge_in_component(const Mesh& mesh, std::int32_t v, std::int32_t component,
                                         const Params& params) {
  const double px = mesh.x[v], py = mesh.y[v];
  double best = std::numeric_limits<double>::infinity();
  std::int32_t best_e = -1;
  auto consider = [&](std::uint32_t ei) {
    const auto& e = edges_[ei];
    if (component_[e[0]] != component) return;
    double t;
    const double d = std::sqrt(segment_closest(px, py, mesh.x[e[0]], mesh.y[e[0]], mesh.x[e[1]], mesh.y[e[1]], t));
    if (!better(d, e, best, best_e, edges_)) return;
    if (adjacent_or_self(v, e[0]) || adjacent_or_self(v, e[1])) return;
    best = d;
    best_e = static_cast<std::int32_t>(ei);
  };
  bool found = false;
  if (cell_i_[v] != kNoCell) {
    const std::int64_t ci = cell_i_[v], cj = cell_j_[v];
    for (int ring = 0; ring <= params.max_rings; ++ring) {
      for (std::int64_t i = ci - ring; i <= ci + ring; ++i)
        for (std::int64_t j = cj - ring; j <= cj + ring; ++j) {
          if (std::max(std::abs(i - ci), std::abs(j - cj)) != ring) {
            j = cj + ring - 1;  // inside the ring: jump to its far side
            continue;
          }
          const std::size_t b = hash_cell(i, j, table_size_);
          for (std::uint32_t k = edge_offset_[b]; k < edge_offset_[b + 1]; ++k) consider(edge_items_[k]);
        }
      // Edges not met yet lie in rings > ring, at least ring·h away.
      if (best <= static_cast<double>(ring) * h_ * (1 - 1e-9)) {
        found = true;
        break;
      }
    }
  }
  if (!found) {
    ++stats_.brute_force_fallbacks;
    for (std::uint32_t ei = 0; ei < edges_.size(); ++ei) consider(ei);
  }
  best_d_[v] = best;
  best_e_[v] = best_e;
}

void apply(std::span<const Contact> contacts, std::span<double> x, std::span<double> y, std::span<double> vx,
           std::span<double> vy, std::span<const double> mass, const ResponseParams& params) {
  const bool velocities = vx.size() == x.size() && vy.size() == y.size();
  auto w = [&](std::int32_t i) { return mass.size() == x.size() ? 1.0 / mass[i] : 1.0; };
  for (const Contact& c : contacts) {
    const double wv = w(c.vertex), wa = w(c.a), wb = w(c.b);
    const double ga = 1 - c.t, gb = c.t;  // the edge point's weights
    const double denom = wv + ga * ga * wa + gb * gb * wb;
    if (!(denom > 0)) continue;
    // Position: raise the separation (v − p)·n by depth·stiffness with p = ga·a + gb·b held
    // at fixed t; the impulses wv·λ, −ga·wa·λ, −gb·wb·λ (times masses) sum to zero.
    const double lambda = params.stiffness * c.depth / denom;
    x[c.vertex] += wv * lambda * c.nx, y[c.vertex] += wv * lambda * c.ny;
    x[c.a] -= ga * wa * lambda * c.nx, y[c.a] -= ga * wa * lambda * c.ny;
    x[c.b] -= gb * wb * lambda * c.nx, y[c.b] -= gb * wb * lambda * c.ny;
    if (!velocities) continue;
    // Velocity: remove the approaching part of the relative normal velocity.
    const double rvx = vx[c.vertex] - ga * vx[c.a] - gb * vx[c.b];
    const double rvy = vy[c.vertex] - ga * vy[c.a] - gb * vy[c.b];
    const double vn = rvx * c.nx + rvy * c.ny;
    if (vn >= 0) continue;
    const double j = -params.velocity_damping * vn / denom;
    vx[c.vertex] += wv * j * c.nx, vy[c.vertex] += wv * j * c.ny;
    vx[c.a] -= ga * wa * j * c.nx, vy[c.a] -= ga * wa * j * c.ny;
    vx[c.b] -= gb * wb * j * c.nx, vy[c.b] -= gb * wb * j * c.ny;
  }
}

int resolve(Detector& detector, const Mesh& mesh, std::span<double> x, std::span<double> y, std::span<double> vx,
            std::span<double> vy, std::span<const double> mass, const Params& params, const ResponseParams& response,
            int max_iterations) {
  Mesh m = mesh;
  m.x = x;
  m.y = y;
  int iterations = 0;
  for (int it = 0; it < max_iterations; ++it) {
    const auto& contacts = detector.detect(m, params);
    if (contacts.empty()) break;
    ++iterations;
    apply(contacts, x, y, vx, vy, mass, response);
    bool inside = false;
    for (const Contact& c : contacts) inside = inside || c.inside;
    if (!inside) break;
  }
  return iterations;
}

}  // namespace sds::collision
