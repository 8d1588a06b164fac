// The spatial hash tables' sizes (2D and 3D detectors): primes roughly doubling, at least
// twice the number of hashed items (Teschner et al. 2003: a prime size spreads the hash).
#pragma once

#include <cstddef>
#include <iterator>

namespace sds::collision {

inline std::size_t hash_table_size(std::size_t items) {
  constexpr std::size_t kPrimes[] = {1031,    2053,    4099,     8209,     16411,    32771,
                                     65537,   131101,  262147,   524309,   1048583,  2097169,
                                     4194319, 8388617, 16777259, 33554467, 67108879, 134217757};
  for (std::size_t p : kPrimes)
    if (p >= 2 * items) return p;
  return kPrimes[std::size(kPrimes) - 1];
}

}  // namespace sds::collision
