// Software rasteriser for the 3D surface picture, and its PNG (cairo draws the text and
// encodes the image); see surface_picture.h.
#include "io/atomic_file.h"
#include "io/surface_picture.h"
#include "io/text.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>

namespace sds::io {

namespace {

constexpr double kHeader = 44, kLegend = 110, kMargin = 16;
constexpr double kAmbient = 0.2, kKey = 0.65, kFill = 0.3;

struct View {
  double r[3], u[3], f[3];  // right, up, forward (into the screen)
  double scale = 1, ox = 0, oy = 0;
};

double dot3(const double* a, double x, double y, double z) { return a[0] * x + a[1] * y + a[2] * z; }

View make_view(const SurfaceFrame& s, const SurfacePictureOptions& o, double left, double top, double w, double h) {
  View v;
  const double az = o.azimuth * std::numbers::pi / 180, el = o.elevation * std::numbers::pi / 180;
  v.f[0] = -std::cos(el) * std::cos(az), v.f[1] = -std::cos(el) * std::sin(az), v.f[2] = -std::sin(el);
  // right = f × z (normalised), up = right × f
  double rx = v.f[1], ry = -v.f[0];
  const double rl = std::hypot(rx, ry);
  if (rl > 1e-9) rx /= rl, ry /= rl;
  else rx = 1, ry = 0;  // looking straight down or up
  v.r[0] = rx, v.r[1] = ry, v.r[2] = 0;
  v.u[0] = v.r[1] * v.f[2] - v.r[2] * v.f[1];
  v.u[1] = v.r[2] * v.f[0] - v.r[0] * v.f[2];
  v.u[2] = v.r[0] * v.f[1] - v.r[1] * v.f[0];
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (std::size_t i = 0; i < s.vertex_count(); ++i) {
    const double sx = dot3(v.r, s.x[i], s.y[i], s.z[i]), sy = dot3(v.u, s.x[i], s.y[i], s.z[i]);
    if (!std::isfinite(sx) || !std::isfinite(sy)) continue;
    x0 = std::min(x0, sx), x1 = std::max(x1, sx), y0 = std::min(y0, sy), y1 = std::max(y1, sy);
  }
  if (!(x1 >= x0)) x0 = y0 = -1, x1 = y1 = 1;
  const double span = std::max({x1 - x0, y1 - y0, 1e-300});
  v.scale = std::min(w / std::max(x1 - x0, span * 1e-3), h / std::max(y1 - y0, span * 1e-3));
  v.ox = left + 0.5 * (w - v.scale * (x1 - x0)) - v.scale * x0;
  v.oy = top + 0.5 * (h - v.scale * (y1 - y0)) + v.scale * y1;  // screen y grows downwards
  return v;
}

std::uint32_t pack(double r, double g, double b) {
  auto c = [](double v) { return static_cast<std::uint32_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return (c(r) << 16) | (c(g) << 8) | c(b);
}

}  // namespace

Result render_surface(const SurfaceFrame& s, const SurfacePictureOptions& o, SurfaceImage& img) {
  if (Result r = validate(s); !r) return r;
  if (o.width < 2 * kLegend + 64 || o.height < 2 * kHeader + 64 || o.width > 20000 || o.height > 20000)
    return Result::failure("picture size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                           " is out of range");
  img.width = o.width, img.height = o.height, img.covered = 0;
  img.pixels.assign(std::size_t(o.width) * o.height, 0xffffffu);
  const View v = make_view(s, o, kMargin, kHeader, o.width - kLegend - 2 * kMargin, o.height - kHeader - kMargin);
  const std::size_t n = s.vertex_count();
  std::vector<double> px(n), py(n), pz(n);
  for (std::size_t i = 0; i < n; ++i) {
    px[i] = v.ox + v.scale * dot3(v.r, s.x[i], s.y[i], s.z[i]);
    py[i] = v.oy - v.scale * dot3(v.u, s.x[i], s.y[i], s.z[i]);
    pz[i] = dot3(v.f, s.x[i], s.y[i], s.z[i]);
  }
  const std::vector<Rgb> colour = vertex_colours(s);
  std::vector<float> depth(img.pixels.size(), std::numeric_limits<float>::infinity());
  // Light from the upper left, slightly behind the camera (in view coordinates).
  double light[3];
  for (int k = 0; k < 3; ++k) light[k] = -0.45 * v.r[k] + 0.55 * v.u[k] - 0.7 * v.f[k];
  const double ll = std::sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
  for (double& c : light) c /= ll;
  const bool normals = !s.nx.empty();
  for (const auto& t : s.triangles) {
    const int a = t[0], b = t[1], c = t[2];
    // Face normal (also the back-face test: the surface is closed and oriented outward).
    const double e1x = s.x[b] - s.x[a], e1y = s.y[b] - s.y[a], e1z = s.z[b] - s.z[a];
    const double e2x = s.x[c] - s.x[a], e2y = s.y[c] - s.y[a], e2z = s.z[c] - s.z[a];
    double fn[3] = {e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x};
    const double fl = std::sqrt(fn[0] * fn[0] + fn[1] * fn[1] + fn[2] * fn[2]);
    if (!(fl > 0)) continue;
    for (double& q : fn) q /= fl;
    if (dot3(v.f, fn[0], fn[1], fn[2]) > 0) continue;  // facing away
    const double area = (px[b] - px[a]) * (py[c] - py[a]) - (py[b] - py[a]) * (px[c] - px[a]);
    if (!(std::abs(area) > 1e-12) || !std::isfinite(area)) continue;
    const int x0 = std::max(0, int(std::floor(std::min({px[a], px[b], px[c]}))));
    const int x1 = std::min(o.width - 1, int(std::ceil(std::max({px[a], px[b], px[c]}))));
    const int y0 = std::max(0, int(std::floor(std::min({py[a], py[b], py[c]}))));
    const int y1 = std::min(o.height - 1, int(std::ceil(std::max({py[a], py[b], py[c]}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double qx = x + 0.5, qy = y + 0.5;
        const double wa = ((px[b] - qx) * (py[c] - qy) - (py[b] - qy) * (px[c] - qx)) / area;
        const double wb = ((px[c] - qx) * (py[a] - qy) - (py[c] - qy) * (px[a] - qx)) / area;
        const double wc = 1 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const float z = static_cast<float>(wa * pz[a] + wb * pz[b] + wc * pz[c]);
        const std::size_t p = std::size_t(y) * o.width + x;
        if (!(z < depth[p])) continue;
        if (depth[p] == std::numeric_limits<float>::infinity()) ++img.covered;
        depth[p] = z;
        double nrm[3] = {fn[0], fn[1], fn[2]};
        if (normals) {
          nrm[0] = wa * s.nx[a] + wb * s.nx[b] + wc * s.nx[c];
          nrm[1] = wa * s.ny[a] + wb * s.ny[b] + wc * s.ny[c];
          nrm[2] = wa * s.nz[a] + wb * s.nz[b] + wc * s.nz[c];
        }
        const double nl = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        // A key light from the upper left and a weaker fill from the camera (sides facing away
        // from the key stay readable).
        const double key = nl > 0 ? std::max(0.0, (nrm[0] * light[0] + nrm[1] * light[1] + nrm[2] * light[2]) / nl) : 0;
        const double fill = nl > 0 ? std::max(0.0, -(nrm[0] * v.f[0] + nrm[1] * v.f[1] + nrm[2] * v.f[2]) / nl) : 0;
        const double shade = std::min(1.0, kAmbient + kKey * key + kFill * fill);
        const Rgb& ca = colour[a];
        const Rgb& cb = colour[b];
        const Rgb& cc = colour[c];
        img.pixels[p] = pack(shade * (wa * ca.r + wb * cb.r + wc * cc.r), shade * (wa * ca.g + wb * cb.g + wc * cc.g),
                             shade * (wa * ca.b + wb * cb.b + wc * cc.b));
      }
  }
  return Result::success();
}

namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

cairo_status_t write_to_file(void* closure, const unsigned char* data, unsigned int length) {
  return static_cast<AtomicFile*>(closure)->write(data, length) ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Title, "step N   t = T", and (with a scalar) a vertical viridis bar with its range.
void draw_text(cairo_t* cr, const SurfaceFrame& s, const SurfacePictureOptions& o) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 13);
  if (!o.title.empty()) cairo_move_to(cr, kMargin, 18), cairo_show_text(cr, o.title.c_str());
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const std::string caption = "step " + std::to_string(s.step) + "   t = " + short_number(s.time);
  cairo_move_to(cr, kMargin, 36);
  cairo_show_text(cr, caption.c_str());
  if (s.scalar.empty()) return;
  double lo, hi;
  colour_range(s, lo, hi);
  const double bx = o.width - kLegend + 20, by = kHeader + 20, bw = 16, bh = std::min(300.0, o.height - by - 40);
  cairo_move_to(cr, bx, by - 10);
  cairo_show_text(cr, (s.scalar_name.empty() ? std::string("scalar") : s.scalar_name).c_str());
  cairo_pattern_t* g = cairo_pattern_create_linear(0, by + bh, 0, by);
  for (int k = 0; k < kViridisKeys; ++k)
    cairo_pattern_add_color_stop_rgb(g, k / double(kViridisKeys - 1), kViridis[k].r, kViridis[k].g, kViridis[k].b);
  cairo_rectangle(cr, bx, by, bw, bh);
  cairo_set_source(cr, g);
  cairo_fill(cr);
  cairo_pattern_destroy(g);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, bx + bw + 6, by + 5);
  cairo_show_text(cr, short_number(hi).c_str());
  cairo_move_to(cr, bx + bw + 6, by + bh + 4);
  cairo_show_text(cr, short_number(lo).c_str());
}

Result encode(const SurfaceImage& img, const SurfaceFrame& s, const SurfacePictureOptions& o,
              const std::filesystem::path& path) {
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, img.width, img.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    return Result::failure("cairo: " + std::string(cairo_status_to_string(cairo_surface_status(surface.get()))));
  cairo_surface_flush(surface.get());
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < img.height; ++y)
    std::copy_n(img.pixels.data() + std::size_t(y) * img.width, img.width,
                reinterpret_cast<std::uint32_t*>(data + std::size_t(y) * stride));
  cairo_surface_mark_dirty(surface.get());
  {
    std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    draw_text(cr.get(), s, o);
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
      return Result::failure("cairo: " + std::string(cairo_status_to_string(cairo_status(cr.get()))));
  }
  AtomicFile file;
  if (Result r = file.open(path); !r) return r;
  const cairo_status_t st = cairo_surface_write_to_png_stream(surface.get(), write_to_file, &file);
  if (st != CAIRO_STATUS_SUCCESS) {
    Result r = file.status();
    file.abort();
    if (!r) return r;
    return Result::failure("cairo: " + std::string(cairo_status_to_string(st)));
  }
  return file.commit();
}

}  // namespace

Result write_surface_png(const SurfaceFrame& frame, const std::filesystem::path& path,
                         const SurfacePictureOptions& options) {
  try {
    SurfaceImage image;
    if (Result r = render_surface(frame, options, image); !r)
      return Result::failure("cannot write '" + path.string() + "': " + r.message());
    Result r = encode(image, frame, options, path);
    if (!r && r.message().rfind("cannot", 0) != 0) return Result::failure("cannot write '" + path.string() + "': " + r.message());
    return r;
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path.string() + "': " + e.what());
  }
}

}  // namespace sds::io
