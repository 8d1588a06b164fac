#include "io/series.h"

#include "io/text.h"

#include <system_error>

namespace sds::io {

FrameSeries::FrameSeries(std::filesystem::path out_dir, SeriesFormats formats, PictureOptions picture,
                         VtuOptions vtu)
    : out_dir_(std::move(out_dir)),
      formats_(formats),
      picture_(std::move(picture)),
      vtu_(vtu),
      pvd_(out_dir_ / "series.pvd") {}

std::filesystem::path FrameSeries::frame_path(std::int64_t step, const char* extension) const {
  return out_dir_ / "frames" / (step_name(step) + extension);
}

Result FrameSeries::write(const Frame& frame) {
  try {
    if (frame.step < 0) return Result::failure("cannot write a frame for negative step " + std::to_string(frame.step));
    const std::filesystem::path frames = out_dir_ / "frames";
    std::error_code ec;
    std::filesystem::create_directories(frames, ec);
    if (ec) return io_failure(frames, "create the directory", ec.value());
    if (formats_.vtu) {
      if (Result r = write_vtu(frame, frame_path(frame.step, ".vtu"), vtu_); !r) return r;
    }
    if (formats_.svg) {
      if (Result r = write_svg(frame, frame_path(frame.step, ".svg"), picture_); !r) return r;
    }
    if (formats_.png) {
      if (Result r = write_png(frame, frame_path(frame.step, ".png"), picture_); !r) return r;
    }
    if (formats_.vtu) return pvd_.add(frame.time, "frames/" + step_name(frame.step) + ".vtu");
    return Result::success();
  } catch (const std::exception& e) {
    return Result::failure("cannot write the frame of step " + std::to_string(frame.step) + " in '" +
                           out_dir_.string() + "': " + e.what());
  }
}

}  // namespace sds::io
