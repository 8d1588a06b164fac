#include "surface/output.h"

#include "io/obj.h"
#include "io/text.h"

#include <system_error>

namespace sds::surface {

void to_frame(const Surface& s, std::int64_t step, double time, const std::string& scalar_name, io::SurfaceFrame& f) {
  f.step = step;
  f.time = time;
  f.x = s.x, f.y = s.y, f.z = s.z;
  vertex_normals(s, f.nx, f.ny, f.nz);
  f.triangles = s.triangles;
  f.scalar = s.scalar;
  f.scalar_name = scalar_name;
}

SurfaceOutput::SurfaceOutput(std::filesystem::path out_dir, OutputFormats formats, OutputOptions options)
    : out_dir_(std::move(out_dir)), formats_(formats), options_(std::move(options)) {}

io::Result SurfaceOutput::write(const TetMesh& mesh, std::int64_t step, double time) {
  if (!builder_.build(mesh, options_.surface))
    return io::Result::failure("cannot build the surface of step " + std::to_string(step) + ": " + builder_.error());
  to_frame(builder_.surface(), step, time, options_.scalar_name, frame_);
  frame_.range_min = options_.range_min;
  frame_.range_max = options_.range_max;
  const std::filesystem::path dir = out_dir_ / "frames";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return io::io_failure(dir, "create directory", ec.value());
  const std::string name = io::step_name(step);
  if (formats_.ply)
    if (io::Result r = io::write_ply(frame_, dir / (name + ".ply"), options_.ply); !r) return r;
  if (formats_.obj)
    if (io::Result r = io::write_obj(frame_, dir / (name + ".obj")); !r) return r;
  if (formats_.png)
    if (io::Result r = io::write_surface_png(frame_, dir / (name + ".png"), options_.picture); !r) return r;
  return io::Result::success();
}

}  // namespace sds::surface
