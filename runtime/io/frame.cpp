#include "io/frame.h"

#include <cstring>
#include <set>

namespace sds::io {

Result io_failure(const std::filesystem::path& file, const std::string& what, int err) {
  std::string message = "cannot " + what + " '" + file.string() + "'";
  if (err != 0) message += std::string(": ") + std::strerror(err);
  return Result::failure(std::move(message));
}

const NamedArray* Frame::find(std::string_view name) const {
  for (const NamedArray& a : point_data)
    if (a.name == name) return &a;
  return nullptr;
}

const NamedIntArray* Frame::find_int(std::string_view name) const {
  for (const NamedIntArray& a : int_point_data)
    if (a.name == name) return &a;
  return nullptr;
}

namespace {

Result bad_frame(const std::string& why) { return Result::failure("invalid output frame: " + why); }

}  // namespace

Result validate(const Frame& f) {
  if (f.dimensions != 2 && f.dimensions != 3)
    return bad_frame("dimensions is " + std::to_string(f.dimensions) + ", not 2 or 3");
  const std::size_t n = f.cell_count();
  auto per_cell = [&](std::size_t size, const std::string& what, bool optional) -> Result {
    if (size == n || (optional && size == 0)) return Result::success();
    return bad_frame(what + " has " + std::to_string(size) + " values for " + std::to_string(n) + " cells");
  };
  if (Result r = per_cell(f.y.size(), "y", false); !r) return r;
  if (Result r = per_cell(f.z.size(), "z", f.dimensions == 2); !r) return r;
  if (Result r = per_cell(f.radius.size(), "radius", true); !r) return r;
  std::set<std::string> names;
  if (!f.radius.empty()) names.insert("radius");
  auto name_ok = [&](const std::string& name) -> Result {
    if (name.empty()) return bad_frame("a point array has no name");
    if (!names.insert(name).second) return bad_frame("two point arrays are named '" + name + "'");
    return Result::success();
  };
  for (const NamedArray& a : f.point_data) {
    if (Result r = name_ok(a.name); !r) return r;
    if (Result r = per_cell(a.values.size(), "point array '" + a.name + "'", false); !r) return r;
  }
  for (const NamedIntArray& a : f.int_point_data) {
    if (Result r = name_ok(a.name); !r) return r;
    if (Result r = per_cell(a.values.size(), "point array '" + a.name + "'", false); !r) return r;
  }
  const int k = f.dimensions + 1;
  for (std::size_t s = 0; s < f.simplices.size(); ++s)
    for (int j = 0; j < k; ++j) {
      const std::int32_t c = f.simplices[s][j];
      if (c < 0 || std::size_t(c) >= n)
        return bad_frame("simplex " + std::to_string(s) + " refers to cell " + std::to_string(c) + " of " +
                         std::to_string(n));
    }
  return Result::success();
}

}  // namespace sds::io
