// The 3D picture of a frame (spec §7, frames/step_NNNNNN.png in 3D): the surface drawn by a
// small software rasteriser (orthographic view, z-buffer, per-pixel Lambert shading of the
// interpolated vertex normals) in its viridis vertex colours, with a colour bar and the step
// and time; encoded by cairo.
#pragma once

#include "io/surface_frame.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace sds::io {

struct SurfacePictureOptions {
  int width = 960, height = 720;   // pixels
  double azimuth = 35;             // degrees about +z, from +x: where the camera stands
  double elevation = 25;           // degrees above the xy plane
  std::string title;               // optional first line, e.g. the genome's name
};

// The rendered image without text: 0x00RRGGBB per pixel, row-major, y down; white background.
// `covered` counts the pixels the surface covers (tests check the picture is not empty).
struct SurfaceImage {
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;
  std::size_t covered = 0;
};
Result render_surface(const SurfaceFrame& frame, const SurfacePictureOptions& options, SurfaceImage& image);

Result write_surface_png(const SurfaceFrame& frame, const std::filesystem::path& path,
                         const SurfacePictureOptions& options = {});

}  // namespace sds::io
