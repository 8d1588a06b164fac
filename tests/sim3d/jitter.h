// Test helper: moves every cell of a 3D complex by up to `amount` per axis (uniform, from rng),
// putting a cell back where a move would make one of its tetrahedra non-positive, so that the
// quality flips have work and the complex stays valid.
#pragma once

#include <random>

#include "complex/complex.h"

namespace sds::test {

inline void jitter(Complex& k, std::mt19937_64& rng, double amount) {
  std::uniform_real_distribution<double> d(-amount, amount);
  for (CellIndex c : k.cells()) {
    double* p = k.position_data(c);
    const double old[3] = {p[0], p[1], p[2]};
    for (int i = 0; i < 3; ++i) p[i] += d(rng);
    for (SimplexIndex s : k.incident(c))
      if (!(k.signed_volume(s) > 0)) {
        for (int i = 0; i < 3; ++i) p[i] = old[i];
        break;
      }
  }
}

}  // namespace sds::test
