// The .png renderer: draws a Scene with cairo (the only file that sees cairo).
#include "io/atomic_file.h"
#include "io/picture.h"

#include <cairo.h>

#include <memory>

namespace sds::io {

namespace {

void set_colour(cairo_t* cr, Rgb c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

void draw_cells(cairo_t* cr, const Scene& s) {
  const CellRegions& r = s.regions;
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_width(cr, s.outline_width);
  for (std::size_t p = 0; p < r.polygon_count(); ++p) {
    for (std::uint32_t i = r.start[p]; i < r.start[p + 1]; ++i) {
      if (i == r.start[p])
        cairo_move_to(cr, r.points[i].x, r.points[i].y);
      else
        cairo_line_to(cr, r.points[i].x, r.points[i].y);
    }
    cairo_close_path(cr);
    set_colour(cr, s.fill[p]);
    cairo_fill_preserve(cr);
    if (s.dark_outlines) set_colour(cr, Rgb{0.125, 0.125, 0.125});
    cairo_stroke(cr);
  }
}

void draw_legend(cairo_t* cr, const Scene& s) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, s.font_size);
  cairo_set_source_rgb(cr, 0, 0, 0);
  if (!s.title.empty()) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_move_to(cr, 16, 18);
    cairo_show_text(cr, s.title.c_str());
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  cairo_move_to(cr, 16, 36);
  cairo_show_text(cr, s.caption.c_str());
  if (!s.has_bar) return;
  cairo_move_to(cr, s.bar_x, s.bar_y - 10);
  cairo_show_text(cr, s.bar_label.c_str());
  cairo_pattern_t* gradient = cairo_pattern_create_linear(0, s.bar_y + s.bar_h, 0, s.bar_y);
  for (int k = 0; k < kViridisKeys; ++k) {
    const Rgb c = kViridis[k];
    cairo_pattern_add_color_stop_rgb(gradient, k / double(kViridisKeys - 1), c.r, c.g, c.b);
  }
  cairo_rectangle(cr, s.bar_x, s.bar_y, s.bar_w, s.bar_h);
  cairo_set_source(cr, gradient);
  cairo_fill_preserve(cr);
  cairo_pattern_destroy(gradient);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.5);
  cairo_stroke(cr);
  cairo_set_line_width(cr, 0.8);
  for (const auto& [y, label] : s.ticks) {
    cairo_move_to(cr, s.bar_x + s.bar_w, y);
    cairo_line_to(cr, s.bar_x + s.bar_w + 5, y);
    cairo_stroke(cr);
    cairo_move_to(cr, s.bar_x + s.bar_w + 8, y + 4);
    cairo_show_text(cr, label.c_str());
  }
}

cairo_status_t write_to_file(void* closure, const unsigned char* data, unsigned int length) {
  return static_cast<AtomicFile*>(closure)->write(data, length) ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

Result render_png(const Scene& s, const std::filesystem::path& path) {
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, s.width, s.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    return Result::failure("cannot write '" + path.string() +
                           "': cairo: " + cairo_status_to_string(cairo_surface_status(surface.get())));
  {
    std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    cairo_set_source_rgb(cr.get(), 1, 1, 1);
    cairo_paint(cr.get());
    draw_cells(cr.get(), s);
    draw_legend(cr.get(), s);
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
      return Result::failure("cannot write '" + path.string() + "': cairo: " + cairo_status_to_string(cairo_status(cr.get())));
  }
  AtomicFile file;
  if (Result r = file.open(path); !r) return r;
  const cairo_status_t st = cairo_surface_write_to_png_stream(surface.get(), write_to_file, &file);
  if (st != CAIRO_STATUS_SUCCESS) {
    Result r = file.status();  // our write error, if the failure was ours
    file.abort();
    if (!r) return r;
    return Result::failure("cannot write '" + path.string() + "': cairo: " + cairo_status_to_string(st));
  }
  return file.commit();
}

}  // namespace

Result write_png(const Frame& frame, const std::filesystem::path& path, const PictureOptions& options) {
  try {
    Scene scene;
    if (Result r = build_scene(frame, options, scene); !r)
      return Result::failure("cannot write '" + path.string() + "': " + r.message());
    return render_png(scene, path);
  } catch (const std::exception& e) {
    return Result::failure("cannot write '" + path.string() + "': " + e.what());
  }
}

}  // namespace sds::io
