// The plain description of one output frame: cells as points with per-cell arrays, simplices
// as index tuples. The io library knows nothing about the simulation; the step loop fills this.
#pragma once

#include "io/result.h"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sds::io {

struct NamedArray {
  std::string name;
  std::vector<double> values;  // one per cell
};

struct NamedIntArray {
  std::string name;
  std::vector<std::int32_t> values;  // one per cell
};

struct Frame {
  int dimensions = 2;  // 2: triangles (x, y); 3: tetrahedra (x, y, z)
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<double> x, y, z;  // one per cell; z may be empty in 2D (read as 0)
  std::vector<double> radius;   // one per cell, or empty
  // Cell indices of each simplex; the first dimensions+1 entries are used, the rest ignored.
  std::vector<std::array<std::int32_t, 4>> simplices;
  std::vector<NamedArray> point_data;         // proteins, gene activities, ... (Float64)
  std::vector<NamedIntArray> int_point_data;  // tissue, state, ... (Int32)

  std::size_t cell_count() const { return x.size(); }
  const NamedArray* find(std::string_view name) const;
  const NamedIntArray* find_int(std::string_view name) const;
};

// Checks what the writers rely on: dimensions 2 or 3, every per-cell array one value per cell,
// simplex indices in range, array names non-empty and unique (radius counts as a name).
Result validate(const Frame& frame);

}  // namespace sds::io
