// Quality 2D embryos with CGAL's constrained Delaunay triangulation and mesher (see fill.h).
#include "mesh/fill.h"

#include "complex/spatial_order.h"
#include "topology/topology2d.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <deque>
#include <stdexcept>
#include <vector>

namespace sds::mesh {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vbb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K, Vbb>;
using Fbb = CGAL::Triangulation_face_base_with_info_2<int, K>;
using Cfb = CGAL::Constrained_Delaunay_triangulation_face_base_2<K, CGAL::Constrained_triangulation_face_base_2<K, Fbb>>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K, Cfb>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using Mesher = CGAL::Delaunay_mesher_2<CDT, Criteria>;
using Point = K::Point_2;

constexpr double kCornerTurn = 25.0 * M_PI / 180.0;  // a vertex turning more than this is kept
constexpr double kClearance = 0.55;                   // lattice points keep this·h from the boundary
constexpr std::uint32_t kUnset = 0xffffffffu;

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

// A loop resampled at about spacing h by arc length, keeping its corners.
std::vector<Eigen::Vector2d> resample(const std::vector<Eigen::Vector2d>& loop, double h) {
  const std::size_t n = loop.size();
  std::vector<std::size_t> corners;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector2d u = loop[i] - loop[(i + n - 1) % n], v = loop[(i + 1) % n] - loop[i];
    double turn = std::abs(std::atan2(cross(u, v), u.dot(v)));
    if (turn > kCornerTurn) corners.push_back(i);
  }
  bool smooth = corners.empty();
  if (smooth) corners.push_back(0);
  std::vector<Eigen::Vector2d> out;
  for (std::size_t c = 0; c < corners.size(); ++c) {
    std::size_t from = corners[c], to = corners[(c + 1) % corners.size()];
    // The span from corner `from` to corner `to` (the whole loop when there is one corner).
    std::vector<Eigen::Vector2d> span{loop[from]};
    std::size_t i = from;
    do {
      i = (i + 1) % n;
      span.push_back(loop[i]);
    } while (i != to);
    double len = 0;
    for (std::size_t j = 1; j < span.size(); ++j) len += (span[j] - span[j - 1]).norm();
    long pieces = std::max<long>(smooth ? 3 : 1, std::lround(len / h));
    // Points at arc length len·k/pieces, k = 0..pieces-1.
    double step = len / double(pieces), next = 0, walked = 0;
    std::size_t seg = 1;
    for (long k = 0; k < pieces; ++k, next += step) {
      while (seg + 1 < span.size() && walked + (span[seg] - span[seg - 1]).norm() < next) {
        walked += (span[seg] - span[seg - 1]).norm();
        ++seg;
      }
      double sl = (span[seg] - span[seg - 1]).norm();
      double t = sl > 0 ? std::clamp((next - walked) / sl, 0.0, 1.0) : 0.0;
      out.push_back(span[seg - 1] + t * (span[seg] - span[seg - 1]));
    }
  }
  return out;
}

struct Samples {
  std::vector<std::vector<Eigen::Vector2d>> boundary;  // resampled loops
  std::vector<Eigen::Vector2d> interior;               // lattice points kept
  std::size_t count() const {
    std::size_t c = interior.size();
    for (auto& l : boundary) c += l.size();
    return c;
  }
};

// Boundary samples and the hexagonal lattice points inside, clear of the boundary.
Samples sample(const Outline& o, double h) {
  Samples s;
  for (const auto& l : o.loops) s.boundary.push_back(resample(l, h));
  struct Seg {
    Eigen::Vector2d a, b;
  };
  std::vector<Seg> segs;
  for (const auto& l : s.boundary)
    for (std::size_t i = 0; i < l.size(); ++i) segs.push_back({l[i], l[(i + 1) % l.size()]});
  const Eigen::Vector2d lo = o.bbox_min() - Eigen::Vector2d(h, h), hi = o.bbox_max() + Eigen::Vector2d(h, h);
  // A CSR grid (cell h) of the segments, for the clearance test.
  const double g = h;
  const auto gx = std::int64_t(std::ceil((hi.x() - lo.x()) / g)) + 1, gy = std::int64_t(std::ceil((hi.y() - lo.y()) / g)) + 1;
  std::vector<std::uint32_t> offset(std::size_t(gx * gy) + 1, 0), items;
  auto cell_range = [&](const Seg& e, auto&& visit) {
    Eigen::Vector2d mn = e.a.cwiseMin(e.b), mx = e.a.cwiseMax(e.b);
    auto i0 = std::int64_t((mn.x() - lo.x()) / g), i1 = std::int64_t((mx.x() - lo.x()) / g);
    auto j0 = std::int64_t((mn.y() - lo.y()) / g), j1 = std::int64_t((mx.y() - lo.y()) / g);
    for (auto j = j0; j <= j1; ++j)
      for (auto i = i0; i <= i1; ++i) visit(std::size_t(j * gx + i));
  };
  for (const Seg& e : segs) cell_range(e, [&](std::size_t c) { ++offset[c + 1]; });
  for (std::size_t c = 1; c < offset.size(); ++c) offset[c] += offset[c - 1];
  items.resize(offset.back());
  {
    std::vector<std::uint32_t> cursor(offset.begin(), offset.end() - 1);
    for (std::uint32_t e = 0; e < segs.size(); ++e) cell_range(segs[e], [&](std::size_t c) { items[cursor[c]++] = e; });
  }
  const double clear2 = kClearance * h * kClearance * h;
  auto clear_of_boundary = [&](const Eigen::Vector2d& p) {
    auto ci = std::int64_t((p.x() - lo.x()) / g), cj = std::int64_t((p.y() - lo.y()) / g);
    for (auto j = std::max<std::int64_t>(cj - 1, 0); j <= std::min(cj + 1, gy - 1); ++j)
      for (auto i = std::max<std::int64_t>(ci - 1, 0); i <= std::min(ci + 1, gx - 1); ++i) {
        std::size_t c = std::size_t(j * gx + i);
        for (std::uint32_t k = offset[c]; k < offset[c + 1]; ++k) {
          const Seg& e = segs[items[k]];
          Eigen::Vector2d d = e.b - e.a;
          double t = d.squaredNorm() > 0 ? std::clamp((p - e.a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
          if ((e.a + t * d - p).squaredNorm() < clear2) return false;
        }
      }
    return true;
  };
  // Rows of the lattice: y = j·dy, x = (i + (j odd ? 1/2 : 0))·h; inside by even-odd crossings
  // of the row with the resampled boundary (the polygon that is meshed).
  const double dy = 0.5 * std::sqrt(3.0) * h;
  std::vector<double> xs;
  for (auto j = std::int64_t(std::floor(lo.y() / dy)); double(j) * dy <= hi.y(); ++j) {
    const double y = double(j) * dy;
    xs.clear();
    for (const Seg& e : segs)
      if ((e.a.y() > y) != (e.b.y() > y)) xs.push_back(e.a.x() + (y - e.a.y()) * (e.b.x() - e.a.x()) / (e.b.y() - e.a.y()));
    std::sort(xs.begin(), xs.end());
    const double shift = (j % 2 != 0) ? 0.5 * h : 0.0;
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      auto i0 = std::int64_t(std::ceil((xs[k] - shift) / h)), i1 = std::int64_t(std::floor((xs[k + 1] - shift) / h));
      for (auto i = i0; i <= i1; ++i) {
        Eigen::Vector2d p(double(i) * h + shift, y);
        if (p.x() <= xs[k] || p.x() >= xs[k + 1]) continue;
        // Far from the interval ends and from the row's neighbourhood of the boundary, the
        // grid lookup is skipped: only cells with segments nearby need the test.
        if (clear_of_boundary(p)) s.interior.push_back(p);
      }
    }
  }
  return s;
}

double spacing_for(double area, double perimeter, double cells) {
  // 2A/(sqrt(3) h^2) + P/(2h) + 1 = cells, in u = 1/h: a u^2 + b u + (1 - cells) = 0.
  double a = 2 * area / std::sqrt(3.0), b = 0.5 * perimeter, c = 1 - cells;
  double u = (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
  return 1 / u;
}

// BFS over faces from the infinite face: crossing a constrained edge increases the nesting
// level; faces of odd level are inside (even-odd, as the outline's loops nest).
void mark_domain(CDT& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  std::deque<CDT::Face_handle> border{cdt.infinite_face()};
  std::vector<CDT::Face_handle> next_border;
  int level = 0;
  while (!border.empty()) {
    std::deque<CDT::Face_handle> queue;
    for (auto f : border)
      if (f->info() == -1) f->info() = level, queue.push_back(f);
    border.clear();
    while (!queue.empty()) {
      CDT::Face_handle f = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        CDT::Face_handle n = f->neighbor(i);
        if (n->info() != -1) continue;
        if (cdt.is_constrained(CDT::Edge(f, i))) {
          border.push_back(n);
        } else {
          n->info() = level;
          queue.push_back(n);
        }
      }
    }
    ++level;
  }
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
    f->set_in_domain(!cdt.is_infinite(f) && f->info() % 2 == 1);
}

// Neighbour lists of every cell slot (CSR), from the live triangles: per cell, the other
// vertices of its triangles, sorted and unique (cache-friendly; no global edge sort).
struct Csr {
  std::vector<std::uint32_t> off, adj;
};

Csr neighbour_csr(const Complex& k) {
  const std::size_t n = k.cell_slots();
  Csr g;
  g.off.assign(n + 1, 0);
  for (CellIndex c = 0; c < n; ++c) g.off[c + 1] = k.alive(c) ? std::uint32_t(2 * k.incident(c).size()) : 0;
  for (std::size_t i = 1; i <= n; ++i) g.off[i] += g.off[i - 1];
  g.adj.resize(g.off[n]);
  std::vector<std::uint32_t> len(n, 0);
  for (CellIndex c = 0; c < n; ++c) {
    if (!k.alive(c)) continue;
    std::uint32_t* out = &g.adj[g.off[c]];
    std::uint32_t m = 0;
    for (SimplexIndex s : k.incident(c)) {
      const Simplex& t = k.simplex(s);
      for (int i = 0; i < 3; ++i)
        if (t[i] != c) out[m++] = t[i];
    }
    std::sort(out, out + m);
    len[c] = std::uint32_t(std::unique(out, out + m) - out);
  }
  // Compact the lists.
  std::uint32_t w = 0;
  for (CellIndex c = 0; c < n; ++c) {
    std::uint32_t from = g.off[c];
    g.off[c] = w;
    for (std::uint32_t i = 0; i < len[c]; ++i) g.adj[w++] = g.adj[from + i];
  }
  g.off[n] = w;
  g.adj.resize(w);
  return g;
}

bool star_positive(const Complex& k, CellIndex c) {
  for (SimplexIndex s : k.incident(c)) {
    const Simplex& t = k.simplex(s);
    if (!topo2d::well_shaped(k.pos2(t[0]), k.pos2(t[1]), k.pos2(t[2]))) return false;
  }
  return true;
}

// Laplacian smoothing of the cells within `depth` edges of the boundary (the lattice beyond
// is already regular; `boundary` marks the constrained vertices), then Delaunay flips; a move
// is kept only if the star stays positive.
void smooth_band(Complex& k, const std::vector<std::uint8_t>& boundary, int depth, int sweeps) {
  const std::size_t n = k.cell_slots();
  Csr g = neighbour_csr(k);
  std::vector<int> dist(n, -1);
  std::vector<CellIndex> frontier, band;
  for (CellIndex c = 0; c < n; ++c)
    if (k.alive(c) && boundary[c]) dist[c] = 0, frontier.push_back(c);
  for (int d = 1; d <= depth; ++d) {
    std::vector<CellIndex> next;
    for (CellIndex c : frontier)
      for (std::uint32_t i = g.off[c]; i < g.off[c + 1]; ++i)
        if (dist[g.adj[i]] < 0) dist[g.adj[i]] = d, next.push_back(g.adj[i]);
    band.insert(band.end(), next.begin(), next.end());
    frontier = std::move(next);
  }
  std::sort(band.begin(), band.end());
  for (int sweep = 0; sweep < sweeps; ++sweep)
    for (CellIndex c : band) {
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (std::uint32_t i = g.off[c]; i < g.off[c + 1]; ++i) mean += k.pos2(g.adj[i]);
      mean /= double(g.off[c + 1] - g.off[c]);
      Eigen::Vector2d old = k.pos2(c);
      k.pos2(c) = old + 0.6 * (mean - old);
      if (!star_positive(k, c)) k.pos2(c) = old;
    }
  topo2d::balance(k, 8);
}

}  // namespace

Complex fill(const Outline& outline, std::int64_t cells, FillReport* report) {
  if (outline.loops.empty()) throw std::invalid_argument("fill: the outline has no loops");
  if (cells < 1) throw std::invalid_argument("fill: cells must be >= 1");
  const double target = double(std::max<std::int64_t>(cells, 3));
  const double area = outline.area(), perimeter = outline.perimeter();
  double h = spacing_for(area, perimeter, target);
  Samples s = sample(outline, h);
  // Correct the spacing from the actual count (~1/h^2 inside, ~1/h on the boundary); the count
  // moves in jumps for small embryos, so keep the best of a few corrections.
  double best_h = h;
  std::size_t best_count = s.count();
  for (int it = 0; it < 8 && std::abs(double(s.count()) - target) > 0.01 * target; ++it) {
    double ratio = double(s.count()) / target;
    double exponent = s.interior.size() > s.count() / 2 ? 0.5 : 0.75;
    h *= std::pow(ratio, exponent * (it < 3 ? 1.0 : 0.5));
    s = sample(outline, h);
    if (std::abs(double(s.count()) - target) < std::abs(double(best_count) - target)) best_h = h, best_count = s.count();
  }
  if (h != best_h) h = best_h, s = sample(outline, h);
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&](const char* what) {
    if (!std::getenv("SDS_FILL_TIMING")) return;
    auto t1 = std::chrono::steady_clock::now();
    std::fprintf(stderr, "fill: %-10s %.3f s\n", what, std::chrono::duration<double>(t1 - t0).count());
    t0 = t1;
  };
  lap("sample");
  CDT cdt;
  for (const auto& loop : s.boundary) {
    std::vector<CDT::Vertex_handle> vs;
    for (const auto& p : loop) vs.push_back(cdt.insert(Point(p.x(), p.y())));
    for (std::size_t i = 0; i < vs.size(); ++i)
      if (vs[i] != vs[(i + 1) % vs.size()]) cdt.insert_constraint(vs[i], vs[(i + 1) % vs.size()]);
  }
  std::vector<Point> pts;
  pts.reserve(s.interior.size());
  for (const auto& p : s.interior) pts.emplace_back(p.x(), p.y());
  cdt.insert(pts.begin(), pts.end());
  std::size_t inserted = cdt.number_of_vertices();
  lap("cdt");
  mark_domain(cdt);
  lap("mark");
  Mesher mesher(cdt, Criteria(0.125, 0));  // B = 0.125: every angle >= 20.7 degrees, no size bound
  mesher.init(true);
  mesher.refine_mesh();
  lap("refine");

  // Cells are numbered along a Hilbert curve (neighbours get nearby indices: the step's
  // per-cell gathers stay in cache) and triangles follow their smallest cell.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = kUnset;
  std::vector<CDT::Vertex_handle> used;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    for (int i = 0; i < 3; ++i)
      if (f->vertex(i)->info() == kUnset) {
        f->vertex(i)->info() = 0;
        used.push_back(f->vertex(i));
      }
  }
  std::vector<std::array<double, 2>> points(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) points[i] = {used[i]->point().x(), used[i]->point().y()};
  Complex k(2);
  for (std::size_t i : spatial_order<2>(points))
    used[i]->info() = k.add_cell(Eigen::Vector2d(points[i][0], points[i][1]), 0.5 * h);
  std::vector<std::uint8_t> on_boundary(k.cell_slots(), 0);
  std::vector<std::array<CellIndex, 3>> faces;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    std::array<CellIndex, 3> c;
    for (int i = 0; i < 3; ++i) c[i] = f->vertex(i)->info();
    for (int i = 0; i < 3; ++i)
      if (cdt.is_constrained(CDT::Edge(f, i)) || !f->neighbor(i)->is_in_domain())
        on_boundary[c[(i + 1) % 3]] = on_boundary[c[(i + 2) % 3]] = 1;
    faces.push_back(c);  // CGAL faces are counter-clockwise
  }
  std::stable_sort(faces.begin(), faces.end(), [](const auto& a, const auto& b) {
    return std::min({a[0], a[1], a[2]}) < std::min({b[0], b[1], b[2]});
  });
  for (const auto& c : faces) k.add_triangle(c[0], c[1], c[2]);
  lap("complex");
  smooth_band(k, on_boundary, 3, 4);
  lap("smooth");
  set_rest_radii(k);
  lap("radii");
  if (report) {
    report->spacing = h;
    report->requested = cells;
    report->steiner = std::int64_t(cdt.number_of_vertices()) - std::int64_t(inserted);
  }
  return k;
}

Complex disk(double radius, std::int64_t cells, FillReport* report) {
  double h = spacing_for(M_PI * radius * radius, 2 * M_PI * radius, double(std::max<std::int64_t>(cells, 3)));
  return fill(disk_outline(radius, h), cells, report);
}

Complex ellipse(double rx, double ry, std::int64_t cells, FillReport* report) {
  double p = M_PI * (3 * (rx + ry) - std::sqrt((3 * rx + ry) * (rx + 3 * ry)));
  double h = spacing_for(M_PI * rx * ry, p, double(std::max<std::int64_t>(cells, 3)));
  return fill(ellipse_outline(rx, ry, h), cells, report);
}

Complex rect(double width, double height, std::int64_t cells, FillReport* report) {
  return fill(rect_outline(width, height, 0), cells, report);
}

void set_rest_radii(Complex& k) {
  const std::size_t n = k.cell_slots();
  Csr g = neighbour_csr(k);
  std::vector<double> len(g.adj.size());
  std::vector<double> r(n, 0.0);
  for (CellIndex c = 0; c < n; ++c) {
    if (!k.alive(c) || g.off[c] == g.off[c + 1]) continue;
    double sum = 0;
    for (std::uint32_t i = g.off[c]; i < g.off[c + 1]; ++i) sum += len[i] = (k.pos2(c) - k.pos2(g.adj[i])).norm();
    r[c] = 0.5 * sum / double(g.off[c + 1] - g.off[c]);
  }
  // Gauss-Seidel on the normal equations of min sum_e (r_a + r_b - |e|)^2:
  // r_a = mean over a's edges of (|e| - r_b). The system (signless Laplacian of a graph with
  // triangles, hence odd cycles) is positive definite, so this converges. Each radius stays
  // within [0.2, 0.8] of its mean edge so that no cell gets a degenerate rest shape. Stops when
  // no radius changes by more than 1e-6 of its mean edge.
  for (int it = 0; it < 50; ++it) {
    double worst = 0;
    for (CellIndex c = 0; c < n; ++c) {
      if (!k.alive(c) || g.off[c] == g.off[c + 1]) continue;
      double sum = 0, mean_len = 0;
      for (std::uint32_t i = g.off[c]; i < g.off[c + 1]; ++i) sum += len[i] - r[g.adj[i]], mean_len += len[i];
      double deg = double(g.off[c + 1] - g.off[c]);
      mean_len /= deg;
      double v = std::clamp(sum / deg, 0.2 * mean_len, 0.8 * mean_len);
      worst = std::max(worst, std::abs(v - r[c]) / mean_len);
      r[c] = v;
    }
    if (worst < 1e-6) break;
  }
  for (CellIndex c = 0; c < n; ++c)
    if (k.alive(c) && r[c] > 0) k.set_radius(c, r[c]);
}

Quality measure(const Complex& k) {
  Quality q;
  q.min_angle = 180;
  std::vector<std::array<CellIndex, 2>> edges;
  std::size_t tris = 0;
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s) {
    if (!k.simplex_alive(s)) continue;
    const Simplex& t = k.simplex(s);
    double smallest = 180;
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector2d p = k.pos2(t[i]), a = k.pos2(t[(i + 1) % 3]) - p, b = k.pos2(t[(i + 2) % 3]) - p;
      double ang = std::atan2(std::abs(cross(a, b)), a.dot(b)) * 180 / M_PI;
      smallest = std::min(smallest, ang);
      q.max_angle = std::max(q.max_angle, ang);
      edges.push_back({std::min(t[i], t[(i + 1) % 3]), std::max(t[i], t[(i + 1) % 3])});
    }
    q.min_angle = std::min(q.min_angle, smallest);
    q.mean_min_angle += smallest;
    ++tris;
  }
  if (tris) q.mean_min_angle /= double(tris);
  std::sort(edges.begin(), edges.end());
  std::vector<std::uint8_t> boundary(k.cell_slots(), 0);
  std::vector<std::size_t> valence(k.cell_slots(), 0);
  std::size_t unique = 0;
  std::vector<double> errs;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) boundary[edges[i][0]] = boundary[edges[i][1]] = 1;
    ++valence[edges[i][0]], ++valence[edges[i][1]];
    double l = (k.pos2(edges[i][0]) - k.pos2(edges[i][1])).norm();
    double err = std::abs(l - (k.radius(edges[i][0]) + k.radius(edges[i][1]))) / l;
    q.max_rest_error = std::max(q.max_rest_error, err);
    q.mean_rest_error += err;
    errs.push_back(err);
    ++unique;
    i = j;
  }
  if (unique) {
    q.mean_rest_error /= double(unique);
    auto at = errs.begin() + std::ptrdiff_t(0.95 * double(errs.size() - 1));
    std::nth_element(errs.begin(), at, errs.end());
    q.p95_rest_error = *at;
  }
  q.min_valence_interior = q.min_valence_boundary = ~std::size_t(0);
  for (CellIndex c = 0; c < k.cell_slots(); ++c) {
    if (!k.alive(c) || valence[c] == 0) continue;
    if (boundary[c]) {
      q.max_valence_boundary = std::max(q.max_valence_boundary, valence[c]);
      q.min_valence_boundary = std::min(q.min_valence_boundary, valence[c]);
    } else {
      q.max_valence_interior = std::max(q.max_valence_interior, valence[c]);
      q.min_valence_interior = std::min(q.min_valence_interior, valence[c]);
    }
  }
  if (q.min_valence_interior == ~std::size_t(0)) q.min_valence_interior = 0;
  if (q.min_valence_boundary == ~std::size_t(0)) q.min_valence_boundary = 0;
  return q;
}

}  // namespace sds::mesh
