// 3D embryos: structured surfaces of the built-in shapes, an OBJ reader, and TetGen filling.
#define TETLIBRARY
#include "topology3d/embryo3d.h"

#include "complex/spatial_order.h"
#include "topology3d/detail.h"
#include "topology3d/topology3d.h"

#include <tetgen.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace sds::mesh3d {
namespace {

// The surface of an nx x ny x nz lattice box [0,nx]x[0,ny]x[0,nz], quads split in two,
// outward-oriented, as integer lattice points (mapped to the shape by the caller).
Surface lattice_box(int nx, int ny, int nz) {
  Surface s;
  const int n[3] = {nx, ny, nz};
  std::map<std::array<int, 3>, int> id;
  auto vertex = [&](std::array<int, 3> p) {
    auto [it, fresh] = id.emplace(p, int(s.points.size()));
    if (fresh) s.points.emplace_back(p[0], p[1], p[2]);
    return it->second;
  };
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // (a, b, c) cyclic: e_b x e_c = e_a
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < n[b]; ++i)
        for (int j = 0; j < n[c]; ++j) {
          int q[4];
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int m = 0; m < 4; ++m) {
            std::array<int, 3> p{};
            p[a] = side ? n[a] : 0;
            p[b] = i + di[m];
            p[c] = j + dj[m];
            q[m] = vertex(p);
          }
          // Counter-clockwise in (b, c) faces +e_a: keep it on the far side, reverse on the near.
          bool diag = (i + j) % 2;  // alternate diagonals: no preferred direction
          std::array<int, 3> t1 = diag ? std::array<int, 3>{q[0], q[1], q[2]} : std::array<int, 3>{q[0], q[1], q[3]};
          std::array<int, 3> t2 = diag ? std::array<int, 3>{q[0], q[2], q[3]} : std::array<int, 3>{q[1], q[2], q[3]};
          if (!side) std::swap(t1[1], t1[2]), std::swap(t2[1], t2[2]);
          s.triangles.push_back(t1);
          s.triangles.push_back(t2);
        }
  }
  return s;
}

double enclosed_volume(const Surface& s) {
  double v = 0;
  for (const auto& t : s.triangles) v += s.points[t[0]].cross(s.points[t[1]]).dot(s.points[t[2]]) / 6.0;
  return v;
}

struct TetgenResult {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 4>> tets;
};

// keep_surface: TetGen inserts no point on the surface (-Y), which the built-in shapes sample at
// the cell spacing themselves. Without it, Delaunay refinement splits the surface wherever
// interior points encroach on it, and the surface ends up several times denser than the
// interior (a 3000-cell sphere was 65% surface cells, of half the interior radius: light
// cells that set the physics sub-step).
TetgenResult run_tetgen(const Surface& s, double max_volume, bool keep_surface, double ratio = 1.6) {
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = int(s.points.size());
  in.pointlist = new REAL[3 * s.points.size()];
  for (std::size_t i = 0; i < s.points.size(); ++i)
    for (int d = 0; d < 3; ++d) in.pointlist[3 * i + d] = s.points[i][d];
  in.numberoffacets = int(s.triangles.size());
  in.facetlist = new tetgenio::facet[s.triangles.size()];
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    tetgenio::facet& f = in.facetlist[i];
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    f.numberofholes = 0;
    f.holelist = nullptr;
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    for (int j = 0; j < 3; ++j) f.polygonlist[0].vertexlist[j] = s.triangles[i][j];
  }
  // p: a piecewise linear complex; q: radius-edge ratio bound (1.6; stricter bounds refine
  // curved surfaces many times over the requested count); a: volume bound; O7: all of TetGen's
  // mesh optimisations (O2, TetGen's default level, with a kept surface: O7 ran for over 15
  // minutes on a 10^5-cell sphere whose surface it may not change, and gave the same meshes on
  // smaller ones); Y: keep the surface; Q: quiet; z: zero-based output.
  std::ostringstream sw;
  sw.precision(17);
  sw << "pq" << ratio << "a" << max_volume << (keep_surface ? "O2QzY" : "O7Qz");
  std::string switches = sw.str();
  try {
    tetrahedralize(switches.data(), &in, &out);
  } catch (int code) {
    throw std::runtime_error("TetGen could not tetrahedralise the surface (error " + std::to_string(code) +
                             "; is it closed and free of self-intersections?)");
  }
  TetgenResult r;
  r.points.resize(out.numberofpoints);
  for (int i = 0; i < out.numberofpoints; ++i)
    r.points[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
  r.tets.resize(out.numberoftetrahedra);
  for (int i = 0; i < out.numberoftetrahedra; ++i)
    for (int j = 0; j < 4; ++j) r.tets[i][j] = out.tetrahedronlist[i * out.numberofcorners + j] - out.firstnumber;
  return r;
}

// Cells: the points some tetrahedron uses, numbered along a Z-order curve of their positions,
// and the tetrahedra in order of their smallest cell, so that the step's per-cell and
// per-tetrahedron passes read nearby memory (TetGen's order is spatially scattered);
// tetrahedra positively oriented; radii from edges.
Complex to_complex(const TetgenResult& r) {
  Complex k(3);
  std::vector<char> used(r.points.size(), 0);
  for (const auto& t : r.tets)
    for (int v : t) used[v] = 1;
  std::vector<int> points;
  std::vector<std::array<double, 3>> where;
  for (std::size_t v = 0; v < r.points.size(); ++v)
    if (used[v]) {
      points.push_back(int(v));
      where.push_back({r.points[v][0], r.points[v][1], r.points[v][2]});
    }
  std::vector<CellIndex> cell(r.points.size(), kNone);
  for (std::size_t i : spatial_order<3>(where)) {
    const int v = points[i];
    cell[v] = k.add_cell(r.points[v].data(), 0.0);
  }
  std::vector<std::pair<CellIndex, int>> tet_order;
  for (std::size_t i = 0; i < r.tets.size(); ++i) {
    const auto& t = r.tets[i];
    tet_order.emplace_back(std::min({cell[t[0]], cell[t[1]], cell[t[2]], cell[t[3]]}), int(i));
  }
  std::sort(tet_order.begin(), tet_order.end());
  std::vector<double> length_sum(k.cell_slots(), 0.0);
  std::vector<int> length_count(k.cell_slots(), 0);
  for (const auto& [first, i] : tet_order) {
    const auto& t = r.tets[static_cast<std::size_t>(i)];
    Simplex s{cell[t[0]], cell[t[1]], cell[t[2]], cell[t[3]]};
    if (k.signed_volume(s) < 0) std::swap(s[2], s[3]);
    k.add_simplex(s);
  }
  for (CellIndex c : k.cells()) {
    const Eigen::Vector3d p(k.position_data(c));
    for (CellIndex n : k.neighbours(c)) {
      length_sum[c] += (Eigen::Vector3d(k.position_data(n)) - p).norm();
      ++length_count[c];
    }
    k.set_radius(c, length_count[c] ? 0.5 * length_sum[c] / length_count[c] : 0.5);
  }
  return k;
}

void check_size(double x, const char* what) {
  if (!(x > 0) || !std::isfinite(x)) throw std::invalid_argument(std::string(what) + " must be positive and finite");
}

// Regular-tetrahedron volume for edge h, the volume bound that gives edges of about h.
double tet_volume(double h) { return h * h * h / (6.0 * std::sqrt(2.0)); }

// The dihedral angle (degrees) below which embryo tetrahedra are improved after TetGen.
constexpr double kTargetDihedral = 15.0;

std::size_t used_points(const TetgenResult& r) {
  std::vector<char> seen(r.points.size(), 0);
  std::size_t used = 0;
  for (const auto& t : r.tets)
    for (int v : t) used += !seen[v], seen[v] = 1;
  return used;
}

// Tetrahedra with two or more faces on the boundary and a tiny dihedral angle are slivers
// between surface points that flips cannot reach; removing one changes the surface by a sliver
// of volume. Removal is kept only if every link stays a sphere or disk.
int peel_slivers(Complex& k, double min_dihedral_deg) {
  const double thr = min_dihedral_deg * M_PI / 180;
  int peeled = 0;
  std::vector<SimplexIndex> one(1);
  std::vector<Simplex> none;
  std::vector<CellIndex> check;
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
    if (!k.simplex_alive(s) || topo3d::min_dihedral(k, s) >= thr) continue;
    const Simplex t = k.simplex(s);
    int boundary_faces = 0;
    for (int skip = 0; skip < 4; ++skip) {
      CellIndex f[3];
      int m = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[m++] = t[i];
      SimplexIndex ts[2];
      boundary_faces += topo3d::detail::tets_with_face(k, f[0], f[1], f[2], ts) == 1;
    }
    if (boundary_faces < 2) continue;
    one[0] = s;
    check.assign(t.begin(), t.end());
    peeled += topo3d::detail::transact(k, one, none, check);
  }
  return peeled;
}

// TetGen, then flips and peeling for the dihedral angles TetGen leaves near curved surfaces.
Complex finish(const TetgenResult& r) {
  Complex k = to_complex(r);
  for (int round = 0; round < 3; ++round) {
    int changed = topo3d::improve_quality(k, {kTargetDihedral, 1 << 30, 4}).flips;
    changed += topo3d::smooth(k, 2);
    changed += peel_slivers(k, kTargetDihedral);
    if (!changed) break;
  }
  return k;
}

// The volume bound adjusted over a few TetGen runs on a fixed surface until the count is near
// `cells`; returns the run nearest it.
TetgenResult tune_volume_bound(const Surface& s, double start_bound, int cells, int runs, bool keep_surface) {
  TetgenResult best;
  double best_error = INFINITY;
  // Refinement cascades make the count jump at some bounds; another radius-edge ratio moves the
  // jumps, so the ratios are tried in turn until one gets near enough.
  for (double ratio : {1.6, 2.0, 1.45}) {
    double bound = start_bound;
    double too_small = 0, too_large = INFINITY;  // bounds known to give too many / too few cells
    for (int run = 0; run < runs; ++run) {
      TetgenResult r = run_tetgen(s, bound, keep_surface, ratio);
      std::size_t used = used_points(r);
      double error = std::abs(double(used) - cells) / cells;
      if (error < best_error) best_error = error, best = std::move(r);
      if (error < 0.03 || used == 0) break;
      (double(used) > cells ? too_small : too_large) = bound;
      // Geometric bisection once bracketed (the count is noisy in the bound), else a step by
      // the count ratio (fewer cells: a larger bound).
      bound = too_small > 0 && std::isfinite(too_large) ? std::sqrt(too_small * too_large)
                                                        : bound * std::clamp(double(used) / cells, 0.25, 4.0);
    }
    if (best_error < 0.08) break;
  }
  return best;
}

// A built-in shape: its surface is sampled at spacing h and kept as it is (TetGen adds points
// inside only), so surface and interior cells are alike in size; h is corrected by the cube
// root of the count ratio over a few runs (the surface's vertex count moves in steps), then
// the volume bound fine-tunes the interior on the best surface.
template <class SurfaceOf>
Complex fill_shape(SurfaceOf&& surface_of, double volume, int cells) {
  double h = 1.4 * std::cbrt(std::sqrt(2.0) * volume / cells), best_h = h;
  double best_error = INFINITY;
  for (int run = 0; run < 4; ++run) {
    std::size_t used = used_points(run_tetgen(surface_of(h), 2 * tet_volume(h), true));
    double error = std::abs(double(used) - cells) / cells;
    if (error < best_error) best_error = error, best_h = h;
    if (error < 0.04 || used == 0) break;
    h *= std::cbrt(std::clamp(double(used) / cells, 0.125, 8.0));
  }
  return finish(tune_volume_bound(surface_of(best_h), 2 * tet_volume(best_h), cells, 6, true));
}

// Midpoint subdivision (each triangle into four, the surface's shape unchanged) until no edge
// is longer than max_edge: a coarse input surface would otherwise be refined by TetGen in
// jumps that make the count hard to steer.
Surface subdivide(Surface s, double max_edge) {
  for (int round = 0; round < 8; ++round) {
    double longest = 0;
    for (const auto& t : s.triangles)
      for (int j = 0; j < 3; ++j) longest = std::max(longest, (s.points[t[j]] - s.points[t[(j + 1) % 3]]).norm());
    if (longest <= max_edge || s.triangles.size() > 2000000) break;
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto [it, fresh] = mid.emplace(std::make_pair(std::min(a, b), std::max(a, b)), int(s.points.size()));
      if (fresh) s.points.push_back(0.5 * (s.points[a] + s.points[b]));
      return it->second;
    };
    std::vector<std::array<int, 3>> out;
    out.reserve(4 * s.triangles.size());
    for (const auto& t : s.triangles) {
      int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      out.push_back({t[0], ab, ca});
      out.push_back({ab, t[1], bc});
      out.push_back({ca, bc, t[2]});
      out.push_back({ab, bc, ca});
    }
    s.triangles = std::move(out);
  }
  return s;
}

}  // namespace

Complex tetrahedralise(const Surface& s, int cells) {
  if (cells < 4) throw std::invalid_argument("an embryo needs at least 4 cells");
  const double volume = std::abs(enclosed_volume(s));
  if (!(volume > 0)) throw std::runtime_error("the surface encloses no volume");
  // The surface's shape is fixed: long edges are subdivided to about the mesh spacing, then the
  // volume bound steers the count.
  const double h = 1.4 * std::cbrt(std::sqrt(2.0) * volume / cells);
  return finish(tune_volume_bound(subdivide(s, 2.5 * h), 2 * tet_volume(h), cells, 8, false));
}

Surface sphere_surface(double rx, double ry, double rz, double spacing) {
  check_size(rx, "rx");
  check_size(ry, "ry");
  check_size(rz, "rz");
  check_size(spacing, "spacing");
  // A cube's surface, each face a grid, warped onto the sphere (tan warp: near-equal cells);
  // each axis has as many grid steps as a quarter of the ellipse along it needs at `spacing`,
  // so that an ellipsoid's surface triangles are as even as a sphere's.
  const double r[3] = {rx, ry, rz};
  int m[3];
  for (int d = 0; d < 3; ++d) m[d] = std::max(2, int(std::lround(M_PI * r[d] / (2 * spacing))));
  Surface s = lattice_box(m[0], m[1], m[2]);
  for (Eigen::Vector3d& p : s.points) {
    Eigen::Vector3d q;
    for (int d = 0; d < 3; ++d) q[d] = std::tan((2.0 * p[d] / m[d] - 1.0) * M_PI / 4);
    q.normalize();
    p = {rx * q.x(), ry * q.y(), rz * q.z()};
  }
  return s;
}

Surface box_surface(double width, double height, double depth, double spacing) {
  check_size(width, "width");
  check_size(height, "height");
  check_size(depth, "depth");
  check_size(spacing, "spacing");
  const double size[3] = {width, height, depth};
  int n[3];
  for (int d = 0; d < 3; ++d) n[d] = std::max(1, int(std::lround(size[d] / spacing)));
  Surface s = lattice_box(n[0], n[1], n[2]);
  for (Eigen::Vector3d& p : s.points)
    for (int d = 0; d < 3; ++d) p[d] = (p[d] / n[d] - 0.5) * size[d];
  return s;
}

Complex ellipsoid(double rx, double ry, double rz, int cells) {
  check_size(rx, "rx");
  check_size(ry, "ry");
  check_size(rz, "rz");
  if (cells < 4) throw std::invalid_argument("an embryo needs at least 4 cells");
  return fill_shape([&](double h) { return sphere_surface(rx, ry, rz, h); }, 4.0 / 3.0 * M_PI * rx * ry * rz, cells);
}

Complex sphere(double radius, int cells) { return ellipsoid(radius, radius, radius, cells); }

Complex box(double width, double height, double depth, int cells) {
  check_size(width, "width");
  check_size(height, "height");
  check_size(depth, "depth");
  if (cells < 4) throw std::invalid_argument("an embryo needs at least 4 cells");
  return fill_shape([&](double h) { return box_surface(width, height, depth, h); }, width * height * depth, cells);
}

CellSizes cell_sizes(const Complex& k) {
  CellSizes out;
  out.smallest_radius = INFINITY;
  for (CellIndex c : k.cells()) {
    const double r = k.radius(c);
    out.smallest_radius = std::min(out.smallest_radius, r);
    if (topo3d::on_boundary(k, c))
      ++out.surface, out.surface_radius += r;
    else
      ++out.interior, out.interior_radius += r;
  }
  if (out.surface) out.surface_radius /= out.surface;
  if (out.interior) out.interior_radius /= out.interior;
  if (!std::isfinite(out.smallest_radius)) out.smallest_radius = 0;
  return out;
}

std::optional<Surface> read_obj(const std::string& path, std::string* error) {
  auto fail = [&](int line, const std::string& what) -> std::optional<Surface> {
    *error = path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what;
    return std::nullopt;
  };
  std::ifstream in(path);
  if (!in) return fail(0, "cannot open the file");
  Surface s;
  std::vector<int> face_line;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::istringstream ls(text);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      Eigen::Vector3d p;
      if (!(ls >> p.x() >> p.y() >> p.z())) return fail(line, "a vertex needs three numbers: 'v x y z'");
      if (!p.allFinite()) return fail(line, "vertex coordinates must be finite");
      s.points.push_back(p);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string item;
      while (ls >> item) {
        std::size_t used = 0;
        long v = 0;
        try {
          v = std::stol(item, &used);
        } catch (...) {
          return fail(line, "face item '" + item + "' is not a vertex index");
        }
        if (used < item.size() && item[used] != '/') return fail(line, "face item '" + item + "' is not a vertex index");
        long n = long(s.points.size());
        long i = v > 0 ? v - 1 : v < 0 ? n + v : -1;
        if (i < 0 || i >= n)
          return fail(line, "vertex index " + std::to_string(v) + " is out of range (" + std::to_string(n) +
                                " vertices so far)");
        idx.push_back(int(i));
      }
      if (idx.size() < 3) return fail(line, "a face needs at least three vertices");
      for (std::size_t j = 1; j + 1 < idx.size(); ++j) {
        std::array<int, 3> t{idx[0], idx[j], idx[j + 1]};
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return fail(line, "the face repeats a vertex");
        s.triangles.push_back(t);
        face_line.push_back(line);
      }
    }
  }
  if (s.triangles.empty()) return fail(0, "no faces: a closed triangulated surface is needed");
  // Closed and consistently oriented: every edge on exactly two faces, once in each direction.
  std::map<std::pair<int, int>, std::vector<std::size_t>> uses;
  for (std::size_t i = 0; i < s.triangles.size(); ++i)
    for (int j = 0; j < 3; ++j) uses[{s.triangles[i][j], s.triangles[i][(j + 1) % 3]}].push_back(i);
  for (const auto& [edge, faces] : uses) {
    auto back = uses.find({edge.second, edge.first});
    std::size_t reverse = back == uses.end() ? 0 : back->second.size();
    std::string name = "edge " + std::to_string(edge.first + 1) + "-" + std::to_string(edge.second + 1);
    if (faces.size() > 1)
      return fail(face_line[faces[1]], name + " runs the same way on two faces (inconsistent orientation, or an edge on more than two faces)");
    if (reverse == 0) return fail(face_line[faces[0]], name + " of this face is on no other face: the surface is not closed");
  }
  const double v = enclosed_volume(s);
  if (!(std::abs(v) > 0)) return fail(0, "the surface encloses no volume");
  if (v < 0)
    for (auto& t : s.triangles) std::swap(t[1], t[2]);
  // Drop unreferenced vertices (TetGen would keep them as isolated points).
  std::vector<int> remap(s.points.size(), -1);
  Surface used;
  for (auto& t : s.triangles)
    for (int& x : t) {
      if (remap[x] < 0) remap[x] = int(used.points.size()), used.points.push_back(s.points[x]);
      x = remap[x];
    }
  used.triangles = std::move(s.triangles);
  return used;
}

std::optional<Complex> mesh(const std::string& path, int cells, std::string* error) {
  std::optional<Surface> s = read_obj(path, error);
  if (!s) return std::nullopt;
  try {
    return tetrahedralise(*s, cells);
  } catch (const std::exception& e) {
    *error = path + ": " + e.what();
    return std::nullopt;
  }
}

}  // namespace sds::mesh3d
