// The frame outputs of one run directory: frames/step_NNNNNN.{vtu,svg,png} and series.pvd,
// each written atomically, the .pvd rewritten after every frame so it lists whole frames only.
#pragma once

#include "io/picture.h"
#include "io/pvd.h"
#include "io/vtu.h"

#include <filesystem>

namespace sds::io {

struct SeriesFormats {
  bool vtu = true;  // also maintains series.pvd
  bool svg = false;
  bool png = false;
};

class FrameSeries {
 public:
  FrameSeries(std::filesystem::path out_dir, SeriesFormats formats, PictureOptions picture = {},
              VtuOptions vtu = {});

  // Creates out_dir/frames if needed, writes this frame in every chosen format and then
  // rewrites series.pvd. Stops at the first failure and returns it (files written before are
  // complete and stay).
  Result write(const Frame& frame);

  const std::filesystem::path& out_dir() const { return out_dir_; }
  std::filesystem::path frame_path(std::int64_t step, const char* extension) const;
  const PvdSeries& pvd() const { return pvd_; }

 private:
  std::filesystem::path out_dir_;
  SeriesFormats formats_;
  PictureOptions picture_;
  VtuOptions vtu_;
  PvdSeries pvd_;
};

}  // namespace sds::io
