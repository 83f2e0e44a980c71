// SplitMix64: a tiny generator with the same sequence on every platform and standard
// library (std::uniform_int_distribution is implementation-defined), so random test
// models are identical on x86-64 and aarch64.
#pragma once

#include <cstdint>

namespace parallax::perception::testing {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform in [lo, hi] (modulo bias is irrelevant for tests).
  int uniform(int lo, int hi) {
    const auto span = static_cast<std::uint64_t>(std::int64_t{hi} - lo + 1);
    return static_cast<int>(lo + static_cast<std::int64_t>(next() % span));
  }
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  std::int8_t int8() { return static_cast<std::int8_t>(uniform(-128, 127)); }

 private:
  std::uint64_t state_;
};

}  // namespace parallax::perception::testing
