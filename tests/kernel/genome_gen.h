// A generator of random valid genomes for the JIT/interpreter equivalence
// tests: it covers every expression form, builtin and action of the spec.
#pragma once
#include <cstdint>
#include <random>
#include <string>

namespace sds::test {

class GenomeGenerator {
 public:
  explicit GenomeGenerator(uint64_t seed) : rng_(seed) {}
  // One runnable genome (2D or 3D at random).
  std::string genome();

 private:
  std::mt19937_64 rng_;
  int dims_ = 2, proteins_ = 1, states_ = 0, fields_ = 0, genes_ = 1, tissues_ = 1, params_ = 0;
  bool in_field_ = false;  // fields may only read positions, time, params, fields
  int field_limit_ = 0;    // a field reads only earlier fields (no cycles)

  int pick(int n) { return static_cast<int>(rng_() % static_cast<uint64_t>(n)); }
  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  std::string literal();
  std::string num(int depth);
  std::string boolean(int depth);
  std::string vec(int depth);
  std::string action();
};

}  // namespace sds::test
