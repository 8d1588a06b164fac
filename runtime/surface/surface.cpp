// Boundary extraction, Loop subdivision and surface checks; see surface.h.
#include "surface/surface.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sds::surface {

namespace {

// Faces of a positive tetrahedron (0, 1, 2, 3), outward, with the opposite corner last.
constexpr int kFaces[4][4] = {{1, 2, 3, 0}, {0, 3, 2, 1}, {0, 1, 3, 2}, {0, 2, 1, 3}};

// Sorts keys lexicographically (key[0] >= 0): a counting sort by key[0], then each run (a
// cell's handful of faces or edges) by std::sort; several times faster than one big sort.
template <std::size_t N>
void sort_keys(SortScratch<N>& s) {
  std::int32_t top = -1;
  for (const auto& k : s.keys) top = std::max(top, k[0]);
  s.offsets.assign(static_cast<std::size_t>(top) + 2, 0);
  for (const auto& k : s.keys) ++s.offsets[k[0] + 1];
  for (std::size_t i = 1; i < s.offsets.size(); ++i) s.offsets[i] += s.offsets[i - 1];
  s.sorted.resize(s.keys.size());
  for (const auto& k : s.keys) s.sorted[s.offsets[k[0]]++] = k;  // offsets[c] ends at the run's end
  std::uint32_t begin = 0;
  for (std::size_t c = 0; c + 1 < s.offsets.size(); ++c) {
    std::sort(s.sorted.begin() + begin, s.sorted.begin() + s.offsets[c]);
    begin = s.offsets[c];
  }
  std::swap(s.keys, s.sorted);
}

// Sorts the half-edges of `faces` by their undirected edge: (low, high, 3·face + k).
void sort_half_edges(const std::vector<std::array<std::int32_t, 3>>& faces, SortScratch<3>& s) {
  s.keys.resize(3 * faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = faces[f][k], b = faces[f][(k + 1) % 3];
      s.keys[3 * f + k] = {std::min(a, b), std::max(a, b), static_cast<std::int32_t>(3 * f + k)};
    }
  sort_keys(s);
}

}  // namespace

bool boundary_faces(std::span<const std::array<std::int32_t, 4>> tets, std::vector<BoundaryFace>& faces,
                    SortScratch<4>& scratch, std::string& error) {
  faces.clear();
  auto& keys = scratch.keys;
  keys.resize(4 * tets.size());
  for (std::size_t t = 0; t < tets.size(); ++t) {
    const auto& c = tets[t];
    if (c[0] == c[1] || c[0] == c[2] || c[0] == c[3] || c[1] == c[2] || c[1] == c[3] || c[2] == c[3]) {
      error = "tetrahedron " + std::to_string(t) + " repeats a cell";
      return false;
    }
    for (int f = 0; f < 4; ++f) {
      std::array<std::int32_t, 3> s{c[kFaces[f][0]], c[kFaces[f][1]], c[kFaces[f][2]]};
      std::sort(s.begin(), s.end());
      keys[4 * t + f] = {s[0], s[1], s[2], static_cast<std::int32_t>(4 * t + f)};
    }
  }
  sort_keys(scratch);
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j][0] == keys[i][0] && keys[j][1] == keys[i][1] && keys[j][2] == keys[i][2]) ++j;
    if (j - i > 2) {
      error = "the face (" + std::to_string(keys[i][0]) + ", " + std::to_string(keys[i][1]) + ", " +
              std::to_string(keys[i][2]) + ") belongs to " + std::to_string(j - i) + " tetrahedra (at most 2)";
      return false;
    }
    if (j == i + 1) {
      const std::int32_t id = keys[i][3];
      const auto& c = tets[id / 4];
      const int* f = kFaces[id % 4];
      faces.push_back({{c[f[0]], c[f[1]], c[f[2]]}, c[f[3]]});
    }
    i = j;
  }
  return true;
}

void vertex_normals(const Surface& s, std::vector<double>& nx, std::vector<double>& ny, std::vector<double>& nz) {
  const std::size_t n = s.vertex_count();
  nx.assign(n, 0.0);
  ny.assign(n, 0.0);
  nz.assign(n, 0.0);
  for (const auto& t : s.triangles) {
    const double ax = s.x[t[1]] - s.x[t[0]], ay = s.y[t[1]] - s.y[t[0]], az = s.z[t[1]] - s.z[t[0]];
    const double bx = s.x[t[2]] - s.x[t[0]], by = s.y[t[2]] - s.y[t[0]], bz = s.z[t[2]] - s.z[t[0]];
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;  // 2·area·normal
    for (std::int32_t v : t) nx[v] += cx, ny[v] += cy, nz[v] += cz;
  }
  for (std::size_t v = 0; v < n; ++v) {
    const double l = std::sqrt(nx[v] * nx[v] + ny[v] * ny[v] + nz[v] * nz[v]);
    if (l > 0) nx[v] /= l, ny[v] /= l, nz[v] /= l;
  }
}

void Subdivider::subdivide(const Surface& in, Surface& out) {
  const std::size_t nv = in.vertex_count(), nf = in.triangles.size();
  const bool scalar = in.scalar.size() == nv;
  sort_half_edges(in.triangles, keys_);
  const auto& keys = keys_.keys;
  // Undirected edges: endpoints, face count, the first two opposite vertices.
  he_edge_.resize(3 * nf);
  edge_a_.clear(), edge_b_.clear(), edge_count_.clear(), opp0_.clear(), opp1_.clear();
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    const std::int32_t e = static_cast<std::int32_t>(edge_a_.size());
    edge_a_.push_back(keys[i][0]);
    edge_b_.push_back(keys[i][1]);
    opp0_.push_back(-1);
    opp1_.push_back(-1);
    for (; j < keys.size() && keys[j][0] == keys[i][0] && keys[j][1] == keys[i][1]; ++j) {
      const std::int32_t he = keys[j][2];
      he_edge_[he] = e;
      const std::int32_t opposite = in.triangles[he / 3][(he % 3 + 2) % 3];
      if (j == i) opp0_[e] = opposite;
      else if (j == i + 1) opp1_[e] = opposite;
    }
    edge_count_.push_back(static_cast<std::int32_t>(j - i));
    i = j;
  }
  const std::size_t ne = edge_a_.size();
  const double* src[4] = {in.x.data(), in.y.data(), in.z.data(), scalar ? in.scalar.data() : nullptr};
  const int channels = scalar ? 4 : 3;
  out.x.resize(nv + ne);
  out.y.resize(nv + ne);
  out.z.resize(nv + ne);
  out.scalar.resize(scalar ? nv + ne : 0);
  double* dst[4] = {out.x.data(), out.y.data(), out.z.data(), scalar ? out.scalar.data() : nullptr};
  // Even (old) vertices: Loop's mask on smooth vertices, the B-spline rule on creases.
  valence_.assign(nv, 0);
  creases_.assign(nv, 0);
  sum_.assign(4 * nv, 0.0);
  crease_sum_.assign(4 * nv, 0.0);
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t a = edge_a_[e], b = edge_b_[e];
    std::vector<double>& acc = edge_count_[e] == 2 ? sum_ : crease_sum_;
    std::vector<std::int32_t>& count = edge_count_[e] == 2 ? valence_ : creases_;
    for (int c = 0; c < channels; ++c) acc[4 * a + c] += src[c][b], acc[4 * b + c] += src[c][a];
    ++count[a], ++count[b];
  }
  for (std::size_t v = 0; v < nv; ++v) {
    for (int c = 0; c < channels; ++c) {
      const double p = src[c][v];
      double q = p;
      if (creases_[v] == 2) {
        q = 0.75 * p + 0.125 * crease_sum_[4 * v + c];
      } else if (creases_[v] == 0 && valence_[v] > 0) {
        const double n = valence_[v];
        const double t = 0.375 + 0.25 * std::cos(2 * std::numbers::pi / n);
        const double beta = (0.625 - t * t) / n;
        q = (1 - n * beta) * p + beta * sum_[4 * v + c];
      }
      dst[c][v] = q;
    }
  }
  // Odd (edge) vertices.
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t a = edge_a_[e], b = edge_b_[e];
    for (int c = 0; c < channels; ++c) {
      double q = 0.5 * (src[c][a] + src[c][b]);
      if (edge_count_[e] == 2) q = 0.375 * (src[c][a] + src[c][b]) + 0.125 * (src[c][opp0_[e]] + src[c][opp1_[e]]);
      dst[c][nv + e] = q;
    }
  }
  // Four triangles per triangle, in the parent's orientation.
  out.triangles.resize(4 * nf);
  const std::int32_t base = static_cast<std::int32_t>(nv);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = in.triangles[f];
    const std::int32_t ab = base + he_edge_[3 * f], bc = base + he_edge_[3 * f + 1], ca = base + he_edge_[3 * f + 2];
    out.triangles[4 * f] = {t[0], ab, ca};
    out.triangles[4 * f + 1] = {ab, t[1], bc};
    out.triangles[4 * f + 2] = {ca, bc, t[2]};
    out.triangles[4 * f + 3] = {ab, bc, ca};
  }
}

bool SurfaceBuilder::build(const TetMesh& mesh, const Options& options) {
  error_.clear();
  const std::size_t n = mesh.x.size();
  if (mesh.y.size() != n || mesh.z.size() != n || (!mesh.radius.empty() && mesh.radius.size() != n) ||
      (!mesh.scalar.empty() && mesh.scalar.size() != n)) {
    error_ = "surface: x, y, z, radius and scalar must have one value per cell (" + std::to_string(n) + " cells)";
    return false;
  }
  if (options.levels < 0 || options.levels > 6) {
    error_ = "surface: subdivision levels must be 0..6, not " + std::to_string(options.levels);
    return false;
  }
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (std::int32_t c : mesh.tets[t])
      if (c < 0 || static_cast<std::size_t>(c) >= n) {
        error_ = "surface: tetrahedron " + std::to_string(t) + " refers to cell " + std::to_string(c) + " of " +
                 std::to_string(n);
        return false;
      }
  if (!boundary_faces(mesh.tets, faces_, keys_, error_)) {
    error_ = "surface: " + error_;
    return false;
  }
  // Level 0: the boundary cells (ascending) and the boundary faces in their numbering.
  local_.assign(n, -1);
  for (const BoundaryFace& f : faces_)
    for (std::int32_t c : f.corners) local_[c] = 0;
  cells_.clear();
  for (std::size_t c = 0; c < n; ++c)
    if (local_[c] == 0) local_[c] = static_cast<std::int32_t>(cells_.size()), cells_.push_back(static_cast<std::int32_t>(c));
  Surface& s = surface_;
  s.x.resize(cells_.size());
  s.y.resize(cells_.size());
  s.z.resize(cells_.size());
  s.scalar.resize(mesh.scalar.empty() ? 0 : cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const std::int32_t c = cells_[i];
    s.x[i] = mesh.x[c], s.y[i] = mesh.y[c], s.z[i] = mesh.z[c];
    if (!mesh.scalar.empty()) s.scalar[i] = mesh.scalar[c];
  }
  s.triangles.resize(faces_.size());
  for (std::size_t f = 0; f < faces_.size(); ++f)
    for (int k = 0; k < 3; ++k) s.triangles[f][k] = local_[faces_[f].corners[k]];
  if (!mesh.radius.empty() && options.inflate != 0) {
    vertex_normals(s, nx_, ny_, nz_);
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const double d = options.inflate * mesh.radius[cells_[i]];
      s.x[i] += d * nx_[i], s.y[i] += d * ny_[i], s.z[i] += d * nz_[i];
    }
  }
  for (int level = 0; level < options.levels; ++level) {
    subdivider_.subdivide(surface_, next_);
    std::swap(surface_, next_);
  }
  return true;
}

Topology topology(const Surface& s) {
  Topology t;
  t.vertices = s.vertex_count();
  t.faces = s.triangles.size();
  SortScratch<3> scratch;
  sort_half_edges(s.triangles, scratch);
  const auto& keys = scratch.keys;
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    int forward = 0;  // traversed low -> high
    for (; j < keys.size() && keys[j][0] == keys[i][0] && keys[j][1] == keys[i][1]; ++j) {
      const std::int32_t he = keys[j][2];
      forward += s.triangles[he / 3][he % 3] == keys[j][0];
    }
    ++t.edges;
    const std::size_t count = j - i;
    if (count == 1) ++t.open_edges;
    if (count > 2) ++t.nonmanifold_edges;
    if (count == 2 && forward != 1) ++t.misoriented_edges;
    i = j;
  }
  t.euler = static_cast<long>(t.vertices) - static_cast<long>(t.edges) + static_cast<long>(t.faces);
  for (const auto& f : s.triangles) {
    const double ax = s.x[f[0]], ay = s.y[f[0]], az = s.z[f[0]];
    const double bx = s.x[f[1]], by = s.y[f[1]], bz = s.z[f[1]];
    const double cx = s.x[f[2]], cy = s.y[f[2]], cz = s.z[f[2]];
    t.volume += (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6;
  }
  return t;
}

}  // namespace sds::surface
