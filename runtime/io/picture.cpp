#include "io/picture.h"

#include "io/atomic_file.h"
#include "io/text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace sds::io {

namespace {

constexpr double kMargin = 16, kHeader = 44, kLegend = 130;

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The values to colour by, as doubles, and the array's name; empty values for "no array".
Result colour_values(const Frame& f, const PictureOptions& o, std::vector<double>& values, std::string& name) {
  name = o.color_by.empty() && !f.radius.empty() ? "radius" : o.color_by;
  if (name.empty()) return Result::success();
  if (name == "radius" && !f.radius.empty()) {
    values = f.radius;
  } else if (const NamedArray* a = f.find(name)) {
    values = a->values;
  } else if (const NamedIntArray* a = f.find_int(name)) {
    values.assign(a->values.begin(), a->values.end());
  } else {
    return Result::failure("no point array named '" + name + "' to colour the picture by");
  }
  return Result::success();
}

void colour_range(const std::vector<double>& values, const PictureOptions& o, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (double v : values)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (o.range_min) lo = *o.range_min;
  if (o.range_max) hi = *o.range_max;
  if (!(hi > lo)) hi = lo + 1;
}

}  // namespace

Result build_scene(const Frame& f, const PictureOptions& o, Scene& s) {
  if (Result r = validate(f); !r) return r;
  if (f.dimensions != 2) return Result::failure("pictures are drawn for 2D frames only");
  if (o.width < 2 * kLegend || o.height < 2 * kHeader || o.width > 20000 || o.height > 20000)
    return Result::failure("picture size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                           " is out of range");
  std::vector<double> values;
  std::string name;
  if (Result r = colour_values(f, o, values, name); !r) return r;

  s = Scene{};
  s.width = o.width;
  s.height = o.height;
  s.regions = cell_regions_2d(f);

  // Fit the regions' bounding box into the plot area, keeping the aspect ratio, y up.
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Point2& p : s.regions.points)
    if (std::isfinite(p.x) && std::isfinite(p.y)) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
  if (!std::isfinite(x0)) x0 = y0 = 0, x1 = y1 = 1;
  const double pw = o.width - kLegend - 2 * kMargin, ph = o.height - kHeader - kMargin;
  const double bw = std::max(x1 - x0, 1e-300), bh = std::max(y1 - y0, 1e-300);
  double scale = std::min(pw / bw, ph / bh);
  if (!std::isfinite(scale) || scale <= 0) scale = 1;
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const double px = kMargin + pw / 2, py = kHeader + ph / 2;
  for (Point2& p : s.regions.points) p = Point2{px + (p.x - cx) * scale, py - (p.y - cy) * scale};

  // Outlines only when regions are several pixels across.
  const std::size_t n = std::max<std::size_t>(f.cell_count(), 1);
  const double spacing = std::sqrt(bw * bh * scale * scale / double(n));
  s.dark_outlines = o.outlines && spacing >= 6;
  s.outline_width = s.dark_outlines ? std::clamp(0.05 * spacing, 0.4, 1.5) : 0.5;

  double lo = 0, hi = 1;
  if (!values.empty()) colour_range(values, o, lo, hi);
  s.fill.resize(s.regions.polygon_count());
  for (std::size_t p = 0; p < s.fill.size(); ++p)
    s.fill[p] = values.empty() ? viridis(0.5) : viridis((values[s.regions.cell[p]] - lo) / (hi - lo));

  if (!values.empty()) {
    s.has_bar = true;
    s.bar_x = o.width - kLegend + 20;
    s.bar_w = 22;
    s.bar_y = kHeader + 24;
    s.bar_h = std::max(40.0, o.height - s.bar_y - 2 * kMargin);
    for (int k = 0; k <= 4; ++k)
      s.ticks.emplace_back(s.bar_y + s.bar_h * (1 - k / 4.0), short_number(lo + (hi - lo) * k / 4.0));
    s.bar_label = name;
  }
  s.title = o.title;
  s.caption = "step " + std::to_string(f.step) + "   t = " + short_number(f.time) + "   " +
              std::to_string(f.cell_count()) + " cells";
  return Result::success();
}

std::string svg_text(const Scene& s) {
  std::string out;
  out.reserve(256 + s.regions.points.size() * 16 + s.fill.size() * 48);
  const std::string w = std::to_string(s.width), h = std::to_string(s.height);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h + "\" viewBox=\"0 0 " + w +
         " " + h + "\">\n";
  out += "<defs><linearGradient id=\"colormap\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (int k = 0; k < kViridisKeys; ++k)
    out += "<stop offset=\"" + number(k / double(kViridisKeys - 1)) + "\" stop-color=\"" + hex(kViridis[k]) + "\"/>";
  out += "</linearGradient></defs>\n";
  out += "<rect width=\"" + w + "\" height=\"" + h + "\" fill=\"#ffffff\"/>\n";
  out += "<g id=\"cells\" stroke-linejoin=\"round\" stroke-width=\"";
  append_fixed(out, s.outline_width, 2);
  out += s.dark_outlines ? "\" stroke=\"#202020\">\n" : "\">\n";
  const CellRegions& r = s.regions;
  for (std::size_t p = 0; p < r.polygon_count();) {
    // One <path> per cell; several subpaths when a cell has several fans.
    const std::int32_t cell = r.cell[p];
    const std::string colour = hex(s.fill[p]);
    out += "<path class=\"cell\" data-cell=\"" + std::to_string(cell) + "\" fill=\"" + colour + "\"";
    if (!s.dark_outlines) out += " stroke=\"" + colour + "\"";
    out += " d=\"";
    for (; p < r.polygon_count() && r.cell[p] == cell; ++p) {
      for (std::uint32_t i = r.start[p]; i < r.start[p + 1]; ++i) {
        out += i == r.start[p] ? 'M' : 'L';
        append_fixed(out, r.points[i].x, 2);
        out += ' ';
        append_fixed(out, r.points[i].y, 2);
      }
      out += 'Z';
    }
    out += "\"/>\n";
  }
  out += "</g>\n<g id=\"legend\" font-family=\"sans-serif\" font-size=\"";
  append_fixed(out, s.font_size, 1);
  out += "\" fill=\"#000000\">\n";
  auto num = [](double v) {
    std::string t;
    append_fixed(t, v, 2);
    return t;
  };
  if (!s.title.empty())
    out += "<text x=\"16\" y=\"18\" font-weight=\"bold\">" + xml_escape(s.title) + "</text>\n";
  out += "<text id=\"caption\" x=\"16\" y=\"36\">" + xml_escape(s.caption) + "</text>\n";
  if (s.has_bar) {
    out += "<text x=\"" + num(s.bar_x) + "\" y=\"" + num(s.bar_y - 10) + "\">" + xml_escape(s.bar_label) + "</text>\n";
    out += "<rect x=\"" + num(s.bar_x) + "\" y=\"" + num(s.bar_y) + "\" width=\"" + num(s.bar_w) + "\" height=\"" +
           num(s.bar_h) + "\" fill=\"url(#colormap)\" stroke=\"#000000\" stroke-width=\"0.5\"/>\n";
    for (const auto& [y, label] : s.ticks) {
      out += "<line x1=\"" + num(s.bar_x + s.bar_w) + "\" y1=\"" + num(y) + "\" x2=\"" + num(s.bar_x + s.bar_w + 5) +
             "\" y2=\"" + num(y) + "\" stroke=\"#000000\" stroke-width=\"0.8\"/>\n";
      out += "<text x=\"" + num(s.bar_x + s.bar_w + 8) + "\" y=\"" + num(y + 4) + "\">" + xml_escape(label) +
             "</text>\n";
    }
  }
  out += "</g>\n</svg>\n";
  return out;
}

Result write_svg(const Frame& frame, const std::filesystem::path& path, const PictureOptions& options) {
  try {
    Scene scene;
    if (Result r = build_scene(frame, options, scene); !r)
      return Result::failure("cannot write '" + path.string() + "': " + r.message());
    return write_file_atomically(path, svg_text(scene));
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path.string() + "': " + e.what());
  }
}

}  // namespace sds::io
