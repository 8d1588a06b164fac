#include "mesh/outline.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <map>

namespace sds::mesh {
namespace {

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

double signed_area(const std::vector<Eigen::Vector2d>& loop) {
  double a = 0;
  for (std::size_t i = 0, n = loop.size(); i < n; ++i) a += cross(loop[i], loop[(i + 1) % n]);
  return 0.5 * a;
}

std::string where(const std::string& name, int line) {
  return line > 0 ? name + ":" + std::to_string(line) + ": " : name + ": ";
}

// Proper or touching intersection of segments pq and rs (collinear overlap included).
bool segments_intersect(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r,
                        const Eigen::Vector2d& s) {
  auto orient = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    double v = cross(b - a, c - a);
    return (v > 0) - (v < 0);
  };
  auto on_segment = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= c.y() &&
           c.y() <= std::max(a.y(), b.y());
  };
  int o1 = orient(p, q, r), o2 = orient(p, q, s), o3 = orient(r, s, p), o4 = orient(r, s, q);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(p, q, r)) return true;
  if (o2 == 0 && on_segment(p, q, s)) return true;
  if (o3 == 0 && on_segment(r, s, p)) return true;
  if (o4 == 0 && on_segment(r, s, q)) return true;
  return false;
}

// Drops repeated consecutive vertices and a closing vertex equal to the first.
void tidy(std::vector<Eigen::Vector2d>& loop) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : loop)
    if (out.empty() || p != out.back()) out.push_back(p);
  while (out.size() > 1 && out.back() == out.front()) out.pop_back();
  loop = std::move(out);
}

// Splits a line into fields at spaces, tabs and commas.
std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == ',' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && !(line[j] == ' ' || line[j] == '\t' || line[j] == ',' || line[j] == '\r')) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool to_number(std::string_view s, double& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

}  // namespace

double Outline::area() const {
  double a = 0;
  for (const auto& l : loops) a += signed_area(l);  // holes are clockwise after normalize()
  return std::abs(a);
}

double Outline::perimeter() const {
  double p = 0;
  for (const auto& l : loops)
    for (std::size_t i = 0, n = l.size(); i < n; ++i) p += (l[(i + 1) % n] - l[i]).norm();
  return p;
}

Eigen::Vector2d Outline::bbox_min() const {
  Eigen::Vector2d m(INFINITY, INFINITY);
  for (const auto& l : loops)
    for (const auto& p : l) m = m.cwiseMin(p);
  return m;
}

Eigen::Vector2d Outline::bbox_max() const {
  Eigen::Vector2d m(-INFINITY, -INFINITY);
  for (const auto& l : loops)
    for (const auto& p : l) m = m.cwiseMax(p);
  return m;
}

bool contains(const Outline& o, const Eigen::Vector2d& p) {
  bool in = false;
  for (const auto& l : o.loops)
    for (std::size_t i = 0, n = l.size(), j = n - 1; i < n; j = i++) {
      const Eigen::Vector2d &a = l[i], &b = l[j];
      if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
        in = !in;
    }
  return in;
}

bool normalize(Outline& o, const std::string& name, std::string* error) {
  o.first_line.resize(o.loops.size(), 0);
  for (std::size_t l = 0; l < o.loops.size(); ++l) {
    tidy(o.loops[l]);
    if (o.loops[l].size() < 3) {
      *error = where(name, o.first_line[l]) + "outline loop " + std::to_string(l + 1) + " has " +
               std::to_string(o.loops[l].size()) + " distinct vertices; a loop needs at least 3";
      return false;
    }
  }
  if (o.loops.empty()) {
    *error = where(name, 0) + "the outline has no vertices (expected lines of 'x y')";
    return false;
  }
  for (std::size_t l = 0; l < o.loops.size(); ++l) {  // all vertices on one line
    const auto& loop = o.loops[l];
    Eigen::Vector2d far = loop[1];
    for (const auto& p : loop)
      if ((p - loop[0]).squaredNorm() > (far - loop[0]).squaredNorm()) far = p;
    bool collinear = true;
    for (const auto& p : loop)
      collinear = collinear && std::abs(cross(far - loop[0], p - loop[0])) <= 1e-12 * (far - loop[0]).squaredNorm();
    if (collinear) {
      *error = where(name, o.first_line[l]) + "outline loop " + std::to_string(l + 1) +
               " encloses no area (its vertices are collinear)";
      return false;
    }
  }
  // Edge intersections, with a uniform grid over the edges' bounding boxes (cell = mean edge).
  struct Edge {
    int loop, index;
    Eigen::Vector2d a, b;
  };
  std::vector<Edge> edges;
  for (std::size_t l = 0; l < o.loops.size(); ++l)
    for (std::size_t i = 0, n = o.loops[l].size(); i < n; ++i)
      edges.push_back({int(l), int(i), o.loops[l][i], o.loops[l][(i + 1) % n]});
  Eigen::Vector2d lo = o.bbox_min();
  Eigen::Vector2d ext = o.bbox_max() - lo;
  const double perimeter = o.perimeter();
  if (!std::isfinite(ext.x()) || !std::isfinite(ext.y()) || !std::isfinite(perimeter)) {
    *error = where(name, 0) + "the outline's coordinates are too large (its extent is not a finite number)";
    return false;
  }
  double mean = perimeter / double(edges.size());
  double h = std::max(mean, 1e-300);
  // Long edges span many cells: h is raised until the edges' boxes cover at most ~16 cells per
  // edge in all, Σ (dx/h + 2)(dy/h + 2) <= 16 n, so no outline can blow the grid up.
  {
    double area_sum = 0, side_sum = 0;
    for (const Edge& e : edges) {
      const Eigen::Vector2d d = (e.b - e.a).cwiseAbs();
      area_sum += d.x() * d.y();
      side_sum += d.x() + d.y();
    }
    const double n = double(edges.size());
    h = std::max(h, (2 * side_sum + std::sqrt(4 * side_sum * side_sum + 48 * n * area_sum)) / (24 * n));
  }
  h = std::max(h, std::max(ext.x(), ext.y()) / 4096.0);
  std::map<std::uint64_t, std::vector<int>> grid;  // ordered: the crossing reported is the same on every run
  auto key = [](std::int64_t i, std::int64_t j) { return (std::uint64_t(i) << 32) ^ std::uint64_t(std::uint32_t(j)); };
  for (int e = 0; e < int(edges.size()); ++e) {
    Eigen::Vector2d mn = edges[e].a.cwiseMin(edges[e].b), mx = edges[e].a.cwiseMax(edges[e].b);
    for (auto i = std::int64_t((mn.x() - lo.x()) / h); i <= std::int64_t((mx.x() - lo.x()) / h); ++i)
      for (auto j = std::int64_t((mn.y() - lo.y()) / h); j <= std::int64_t((mx.y() - lo.y()) / h); ++j)
        grid[key(i, j)].push_back(e);
  }
  std::vector<std::pair<int, int>> tested;
  for (auto& [k, list] : grid)
    for (std::size_t u = 0; u < list.size(); ++u)
      for (std::size_t v = u + 1; v < list.size(); ++v) {
        const Edge &e = edges[list[u]], &f = edges[list[v]];
        int n = int(o.loops[e.loop].size());
        bool consecutive = e.loop == f.loop && ((e.index + 1) % n == f.index || (f.index + 1) % n == e.index);
        if (consecutive) {
          // Consecutive edges share one vertex; they intersect elsewhere only if they fold back.
          const Edge &first = (e.index + 1) % n == f.index ? e : f, &second = &first == &e ? f : e;
          Eigen::Vector2d u1 = first.a - first.b, u2 = second.b - second.a;
          if (std::abs(cross(u1, u2)) > 0 || u1.dot(u2) < 0) continue;
        } else if (!segments_intersect(e.a, e.b, f.a, f.b)) {
          continue;
        }
        auto line = [&](const Edge& x) {
          int base = o.first_line[x.loop];
          return base > 0 ? " (the edge from line " + std::to_string(base + x.index) + ")" : std::string();
        };
        std::ostringstream msg;
        msg << where(name, o.first_line[e.loop] > 0 ? o.first_line[e.loop] + std::max(e.index, f.index) : 0)
            << "the outline intersects itself: edge " << e.index + 1 << " of loop " << e.loop + 1 << line(e)
            << " and edge " << f.index + 1 << " of loop " << f.loop + 1 << line(f)
            << " cross; an outline must be simple polygons that do not touch";
        *error = msg.str();
        return false;
      }
  // A simple loop with no area has collinear vertices (checked after crossings, so that a
  // symmetric bow-tie is reported as the crossing it is).
  for (std::size_t l = 0; l < o.loops.size(); ++l) {
    double a = signed_area(o.loops[l]);
    double scale = (o.loops[l][0] - o.loops[l][1]).squaredNorm();
    for (const auto& p : o.loops[l]) scale = std::max(scale, (p - o.loops[l][0]).squaredNorm());
    if (!(std::abs(a) > 1e-12 * scale)) {
      *error = where(name, o.first_line[l]) + "outline loop " + std::to_string(l + 1) +
               " encloses no area (its vertices are collinear)";
      return false;
    }
  }
  // Nesting depth of each loop (loops do not cross, so one vertex decides).
  for (std::size_t l = 0; l < o.loops.size(); ++l) {
    int depth = 0;
    for (std::size_t m = 0; m < o.loops.size(); ++m) {
      if (m == l) continue;
      Outline one;
      one.loops.push_back(o.loops[m]);
      depth += contains(one, o.loops[l][0]);
    }
    bool ccw = signed_area(o.loops[l]) > 0;
    if (ccw != (depth % 2 == 0)) std::reverse(o.loops[l].begin(), o.loops[l].end());
  }
  return true;
}

bool parse_outline(std::string_view text, const std::string& name, Outline& out, std::string* error) {
  out = Outline{};
  std::vector<Eigen::Vector2d> obj_vertices;
  std::vector<int> obj_lines;
  std::vector<std::vector<long>> obj_loops;
  std::vector<int> obj_loop_lines;
  std::vector<Eigen::Vector2d> current;
  int current_line = 0;
  bool obj = false;
  auto close = [&] {
    if (!current.empty()) {
      out.loops.push_back(std::move(current));
      out.first_line.push_back(current_line);
    }
    current.clear();
  };
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line_no == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // UTF-8 BOM
    for (std::string_view c : {"#", "//"}) {
      std::size_t k = line.find(c);
      if (k != std::string_view::npos) line = line.substr(0, k);
    }
    auto f = fields(line);
    if (f.empty() || f[0] == "end") {
      if (!obj) close();
      if (end == text.size()) break;
      continue;
    }
    if (f[0] == "v" || f[0] == "l" || f[0] == "vn" || f[0] == "vt" || f[0] == "o" || f[0] == "g" || f[0] == "s" ||
        f[0] == "f" || f[0] == "mtllib" || f[0] == "usemtl" || f[0] == "vp") {
      if (!obj && (!current.empty() || !out.loops.empty())) {
        *error = where(name, line_no) + "an OBJ line ('" + std::string(f[0]) +
                 "') in a file of plain 'x y' vertices; use one format per file";
        return false;
      }
      obj = true;
      if (f[0] == "v") {
        double x, y;
        if (f.size() < 3 || !to_number(f[1], x) || !to_number(f[2], y)) {
          *error = where(name, line_no) + "an OBJ vertex needs two numbers, 'v x y [z]'";
          return false;
        }
        if (!std::isfinite(x) || !std::isfinite(y)) {
          *error = where(name, line_no) + "vertex coordinates must be finite";
          return false;
        }
        obj_vertices.emplace_back(x, y);
        obj_lines.push_back(line_no);
      } else if (f[0] == "l") {
        std::vector<long> idx;
        for (std::size_t i = 1; i < f.size(); ++i) {
          std::string_view s = f[i].substr(0, f[i].find('/'));
          long v = 0;
          auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
          if (ec != std::errc() || p != s.data() + s.size() || v == 0) {
            *error = where(name, line_no) + "'" + std::string(f[i]) + "' is not a vertex index (1-based, or negative)";
            return false;
          }
          long n = long(obj_vertices.size());
          long k = v > 0 ? v - 1 : n + v;
          if (k < 0 || k >= n) {
            *error = where(name, line_no) + "vertex index " + std::to_string(v) + " is out of range (" +
                     std::to_string(n) + " vertices so far)";
            return false;
          }
          idx.push_back(k);
        }
        obj_loops.push_back(std::move(idx));
        obj_loop_lines.push_back(line_no);
      }
      if (end == text.size()) break;
      continue;
    }
    if (obj) {
      *error = where(name, line_no) + "'" + std::string(f[0]) + "' in an OBJ file: expected 'v x y [z]' or 'l i j ...'";
      return false;
    }
    double x, y;
    if (!to_number(f[0], x)) {
      *error = where(name, line_no) + "'" + std::string(f[0]) + "' is not a number; expected a vertex 'x y'";
      return false;
    }
    if (f.size() < 2) {
      *error = where(name, line_no) + "a vertex needs two coordinates, 'x y'";
      return false;
    }
    if (!to_number(f[1], y)) {
      *error = where(name, line_no) + "'" + std::string(f[1]) + "' is not a number; expected a vertex 'x y'";
      return false;
    }
    if (!std::isfinite(x) || !std::isfinite(y)) {
      *error = where(name, line_no) + "vertex coordinates must be finite";
      return false;
    }
    if (current.empty()) current_line = line_no;
    current.emplace_back(x, y);
    if (end == text.size()) break;
  }
  if (obj) {
    if (obj_loops.empty() && !obj_vertices.empty()) {
      obj_loops.emplace_back();
      for (long i = 0; i < long(obj_vertices.size()); ++i) obj_loops.back().push_back(i);
      obj_loop_lines.push_back(obj_lines[0]);
    }
    for (std::size_t l = 0; l < obj_loops.size(); ++l) {
      std::vector<Eigen::Vector2d> loop;
      for (long i : obj_loops[l]) loop.push_back(obj_vertices[std::size_t(i)]);
      out.loops.push_back(std::move(loop));
      out.first_line.push_back(obj_loop_lines[l]);
    }
  } else {
    close();
  }
  return normalize(out, name, error);
}

bool read_outline(const std::string& path, Outline& out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open the outline file";
    return false;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return parse_outline(s.str(), path, out, error);
}

void centre(Outline& o) {
  Eigen::Vector2d c = 0.5 * (o.bbox_min() + o.bbox_max());
  for (auto& l : o.loops)
    for (auto& p : l) p -= c;
}

Outline ellipse_outline(double rx, double ry, double spacing) {
  // Fine sampling by angle; the mesher resamples it uniformly by arc length.
  double perimeter = M_PI * (3 * (rx + ry) - std::sqrt((3 * rx + ry) * (rx + 3 * ry)));  // Ramanujan
  int n = std::max(1024, int(std::ceil(16 * perimeter / std::max(spacing, 1e-300))));
  n = std::min(n, 1 << 22);
  Outline o;
  o.loops.emplace_back();
  for (int i = 0; i < n; ++i) {
    double a = 2 * M_PI * i / n;
    o.loops[0].emplace_back(rx * std::cos(a), ry * std::sin(a));
  }
  o.first_line.push_back(0);
  return o;
}

Outline disk_outline(double radius, double spacing) { return ellipse_outline(radius, radius, spacing); }

Outline rect_outline(double width, double height, double) {
  Outline o;
  o.loops.push_back({{-width / 2, -height / 2}, {width / 2, -height / 2}, {width / 2, height / 2}, {-width / 2, height / 2}});
  o.first_line.push_back(0);
  return o;
}

}  // namespace sds::mesh
