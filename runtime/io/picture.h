// 2D pictures of a frame (.svg and .png): every cell's region shaded by one per-cell array on
// the viridis colour map, with a colour bar and the step and time.
#pragma once

#include "io/colormap.h"
#include "io/frame.h"
#include "io/regions.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sds::io {

struct PictureOptions {
  std::string color_by;  // a point_data or int_point_data array; empty: "radius" if the frame has radii
  int width = 960, height = 720;  // pixels
  std::optional<double> range_min, range_max;  // colour range; default: the array's range in this frame
  std::string title;                           // optional first line, e.g. the genome's name
  bool outlines = true;                        // dark borders between regions, when cells are big enough
};

Result write_svg(const Frame& frame, const std::filesystem::path& path, const PictureOptions& options = {});
Result write_png(const Frame& frame, const std::filesystem::path& path, const PictureOptions& options = {});

// What both renderers draw, in pixels (y down). Built once per picture by build_scene.
struct Scene {
  int width = 0, height = 0;
  CellRegions regions;      // pixel coordinates
  std::vector<Rgb> fill;    // per polygon
  bool dark_outlines = false;  // else each region is stroked in its own colour (hides seams)
  double outline_width = 0.5;
  bool has_bar = false;
  double bar_x = 0, bar_y = 0, bar_w = 0, bar_h = 0;  // the colour bar, low value at the bottom
  std::vector<std::pair<double, std::string>> ticks;   // (pixel y, label)
  std::string bar_label;    // the array's name
  std::string caption;      // "step 120   t = 6.25"
  std::string title;
  double font_size = 13;
};

Result build_scene(const Frame& frame, const PictureOptions& options, Scene& scene);
std::string svg_text(const Scene& scene);

}  // namespace sds::io
