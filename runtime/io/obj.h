// Wavefront OBJ surface frames (frames/step_NNNNNN.obj): "v x y z r g b" (the per-vertex colour
// extension MeshLab and Blender read, colours 0..1 on viridis of the scalar), "vn" normals when
// the frame has them, and 1-based faces "f a//a b//b c//c" counter-clockwise seen from outside.
#pragma once

#include "io/surface_frame.h"

#include <filesystem>

namespace sds::io {

// Writes the frame atomically; the header comments give the step, time and colour range.
Result write_obj(const SurfaceFrame& frame, const std::filesystem::path& path);

}  // namespace sds::io
