#include "io/colormap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sds::io {

namespace {
constexpr Rgb rgb(int hex) { return Rgb{((hex >> 16) & 255) / 255.0, ((hex >> 8) & 255) / 255.0, (hex & 255) / 255.0}; }
}  // namespace

const std::array<Rgb, kViridisKeys> kViridis{rgb(0x440154), rgb(0x482475), rgb(0x414487), rgb(0x355f8d),
                                             rgb(0x2a788e), rgb(0x21918c), rgb(0x22a884), rgb(0x44bf70),
                                             rgb(0x7ad151), rgb(0xbddf26), rgb(0xfde725)};

Rgb viridis(double t) {
  if (std::isnan(t)) return Rgb{0.6, 0.6, 0.6};
  t = std::clamp(t, 0.0, 1.0) * (kViridisKeys - 1);
  const int i = std::min(int(t), kViridisKeys - 2);
  const double u = t - i;
  const Rgb a = kViridis[i], b = kViridis[i + 1];
  return Rgb{a.r + u * (b.r - a.r), a.g + u * (b.g - a.g), a.b + u * (b.b - a.b)};
}

std::string hex(Rgb c) {
  auto byte = [](double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

}  // namespace sds::io
