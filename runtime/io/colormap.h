// Perceptual colour map for pictures: viridis (matplotlib's default), as 11 key colours
// interpolated linearly in sRGB; SVG gradients use the same keys, so bar and cells agree.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace sds::io {

struct Rgb {
  double r, g, b;  // 0..1
};

inline constexpr int kViridisKeys = 11;
extern const std::array<Rgb, kViridisKeys> kViridis;  // at t = 0, 0.1, ..., 1

Rgb viridis(double t);  // t clamped to [0, 1]; NaN gives grey
std::string hex(Rgb c);  // "#rrggbb"

}  // namespace sds::io
