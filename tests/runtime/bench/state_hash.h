// A hash of a complex's state for the division benchmarks: equal hashes after the same
// operations mean an optimisation did not change what they do. FNV-1a over the live simplices
// and the live cells' positions and radii, in slot order.
#pragma once

#include "complex/complex.h"

#include <cstdint>

namespace sds::bench {

inline std::uint64_t state_hash(const Complex& k) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
  };
  for (SimplexIndex s = 0; s < k.simplex_slots(); ++s)
    if (k.simplex_alive(s)) mix(k.simplex(s).data(), std::size_t(k.simplex_size()) * sizeof(CellIndex));
  for (CellIndex c = 0; c < k.cell_slots(); ++c)
    if (k.alive(c)) {
      double r = k.radius(c);
      mix(k.position_data(c), std::size_t(k.dim()) * sizeof(double));
      mix(&r, sizeof r);
    }
  return h;
}

}  // namespace sds::bench
