// The 3D surface outputs of one frame: builds the smoothed boundary surface of a tetrahedral
// organism and writes frames/step_NNNNNN.{ply,obj,png} (what `sdsc run --format ply,obj,png`
// writes in 3D). The bridge between sds_surface (geometry) and sds_io (files).
#pragma once

#include "io/ply.h"
#include "io/surface_picture.h"
#include "surface/surface.h"

#include <filesystem>
#include <optional>
#include <string>

namespace sds::surface {

// The surface as an io frame: positions, area-weighted normals, the scalar and its name.
void to_frame(const Surface& surface, std::int64_t step, double time, const std::string& scalar_name,
              io::SurfaceFrame& frame);

struct OutputFormats {
  bool ply = true, obj = false, png = false;
};

struct OutputOptions {
  Options surface;               // subdivision levels, inflation
  std::string scalar_name;       // what TetMesh::scalar is (e.g. the --color protein)
  std::optional<double> range_min, range_max;  // colour range; default: this frame's
  io::PlyOptions ply;
  io::SurfacePictureOptions picture;
};

// Writes out_dir/frames/step_NNNNNN.<ext> for each chosen format (creating frames/), each
// atomically. Stops at the first failure and returns it; a mesh error names the step.
class SurfaceOutput {
 public:
  SurfaceOutput(std::filesystem::path out_dir, OutputFormats formats, OutputOptions options = {});
  io::Result write(const TetMesh& mesh, std::int64_t step, double time);
  const SurfaceBuilder& builder() const { return builder_; }
  const io::SurfaceFrame& frame() const { return frame_; }

 private:
  std::filesystem::path out_dir_;
  OutputFormats formats_;
  OutputOptions options_;
  SurfaceBuilder builder_;
  io::SurfaceFrame frame_;
};

}  // namespace sds::surface
