#include "io/regions.h"

#include <cmath>
#include <numbers>

namespace sds::io {

Point2 triangle_centre(Point2 a, Point2 b, Point2 c) {
  const Point2 centroid{(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3};
  auto dot = [](Point2 o, Point2 p, Point2 q) { return (p.x - o.x) * (q.x - o.x) + (p.y - o.y) * (q.y - o.y); };
  if (dot(a, b, c) < 0 || dot(b, c, a) < 0 || dot(c, a, b) < 0) return centroid;  // obtuse
  const double bx = b.x - a.x, by = b.y - a.y, cx = c.x - a.x, cy = c.y - a.y;
  const double d = 2 * (bx * cy - by * cx);
  const double scale = bx * bx + by * by + cx * cx + cy * cy;
  if (!(std::abs(d) > 1e-12 * scale)) return centroid;  // degenerate (or NaN)
  const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  return Point2{a.x + (cy * b2 - by * c2) / d, a.y + (bx * c2 - cx * b2) / d};
}

namespace {

// A triangle seen from one of its cells: the other two cells counter-clockwise (v, p, q).
struct Corner {
  std::int32_t triangle, p, q;
};

Point2 midpoint(Point2 a, Point2 b) { return Point2{(a.x + b.x) / 2, (a.y + b.y) / 2}; }

}  // namespace

CellRegions cell_regions_2d(const Frame& f) {
  const std::size_t n = f.cell_count();
  auto pos = [&](std::int32_t c) { return Point2{f.x[c], f.y[c]}; };

  // Triangle centres, and each cell's corners (CSR) with counter-clockwise orientation.
  std::vector<Point2> centre(f.simplices.size());
  std::vector<std::uint32_t> first(n + 1, 0);
  for (const auto& s : f.simplices)
    for (int j = 0; j < 3; ++j) ++first[s[j] + 1];
  for (std::size_t i = 0; i < n; ++i) first[i + 1] += first[i];
  std::vector<Corner> corners(first[n]);
  std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
  for (std::size_t t = 0; t < f.simplices.size(); ++t) {
    std::int32_t a = f.simplices[t][0], b = f.simplices[t][1], c = f.simplices[t][2];
    const Point2 pa = pos(a), pb = pos(b), pc = pos(c);
    if ((pb.x - pa.x) * (pc.y - pa.y) - (pb.y - pa.y) * (pc.x - pa.x) < 0) std::swap(b, c);
    centre[t] = triangle_centre(pa, pb, pc);
    const std::int32_t tri = std::int32_t(t);
    corners[fill[a]++] = Corner{tri, b, c};
    corners[fill[b]++] = Corner{tri, c, a};
    corners[fill[c]++] = Corner{tri, a, b};
  }

  CellRegions out;
  out.points.reserve(corners.size() + 3 * n);
  out.start.push_back(0);
  std::vector<char> used;
  for (std::size_t v = 0; v < n; ++v) {
    const Corner* fan = corners.data() + first[v];
    const std::size_t deg = first[v + 1] - first[v];
    const Point2 pv = pos(std::int32_t(v));
    auto close_polygon = [&] {
      out.start.push_back(std::uint32_t(out.points.size()));
      out.cell.push_back(std::int32_t(v));
    };
    if (deg == 0) {  // an isolated cell: a disk
      const double r = f.radius.empty() || !(f.radius[v] > 0) ? 0.5 : f.radius[v];
      for (int k = 0; k < 16; ++k) {
        const double a = 2 * std::numbers::pi * k / 16;
        out.points.push_back(Point2{pv.x + r * std::cos(a), pv.y + r * std::sin(a)});
      }
      close_polygon();
      continue;
    }
    used.assign(deg, 0);
    auto find = [&](auto pred) -> std::size_t {
      for (std::size_t i = 0; i < deg; ++i)
        if (!used[i] && pred(fan[i])) return i;
      return deg;
    };
    for (;;) {
      // Start a fan where no triangle precedes it (a boundary), else anywhere (a closed fan).
      std::size_t i = find([&](const Corner& c) {
        for (std::size_t j = 0; j < deg; ++j)
          if (fan[j].q == c.p && fan[j].triangle != c.triangle) return false;
        return true;
      });
      if (i == deg) i = find([](const Corner&) { return true; });
      if (i == deg) break;
      const std::int32_t first_p = fan[i].p;
      std::int32_t last_q = first_p;
      std::vector<Point2> centres;
      while (i != deg) {
        used[i] = 1;
        centres.push_back(centre[fan[i].triangle]);
        last_q = fan[i].q;
        i = find([&](const Corner& c) { return c.p == last_q; });
      }
      const bool closed = last_q == first_p && centres.size() > 2;
      if (!closed) out.points.push_back(midpoint(pv, pos(first_p)));
      out.points.insert(out.points.end(), centres.begin(), centres.end());
      if (!closed) {
        out.points.push_back(midpoint(pv, pos(last_q)));
        out.points.push_back(pv);
      }
      close_polygon();
    }
  }
  return out;
}

}  // namespace sds::io
