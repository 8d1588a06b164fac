// Heavy validation (the SDS_HEAVY_VALIDATION build option): every topological operation
// re-checks the whole complex after it mutates and throws on a violation. Off by default.
#pragma once

#include "complex/complex.h"

#include <stdexcept>
#include <string>

namespace sds::topo2d {

inline void heavy_validate([[maybe_unused]] const Complex& k, [[maybe_unused]] const char* op) {
#ifdef SDS_HEAVY_VALIDATION
  auto v = k.validate();
  if (!v.empty()) {
    std::string msg = std::string("invariant broken after ") + op + ":";
    for (auto& line : v) msg += "\n  " + line;
    throw std::logic_error(msg);
  }
#endif
}

}  // namespace sds::topo2d
