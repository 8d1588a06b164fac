// Stanford PLY surface frames (frames/step_NNNNNN.ply), for Blender and MeshLab: vertices with
// float x y z, float nx ny nz (when the frame has normals), uchar red green blue (viridis of
// the scalar) and float quality (the scalar itself, MeshLab's per-vertex quality); faces as
// "list uchar int vertex_indices", counter-clockwise seen from outside.
#pragma once

#include "io/surface_frame.h"

#include <filesystem>

namespace sds::io {

struct PlyOptions {
  bool binary = true;  // binary_little_endian (compact, fast); false: ascii (readable)
};

// Writes the frame atomically; header comments give the step, time and colour range.
Result write_ply(const SurfaceFrame& frame, const std::filesystem::path& path, const PlyOptions& options = {});

}  // namespace sds::io
