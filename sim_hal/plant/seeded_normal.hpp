// A small seeded Gaussian generator (splitmix64 + Box–Muller). Written out rather than
// std::normal_distribution because the standard leaves that algorithm to the library, and
// a seed must give the same noise on every toolchain (x86-64 host and aarch64 cross).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace parallax::sim {

class SeededNormal {
 public:
  explicit SeededNormal(std::uint64_t seed) : state_(seed) {}

  // Uniform in [0, 1).
  double uniform() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    z ^= z >> 31U;
    return static_cast<double>(z >> 11U) * 0x1.0p-53;
  }

  // Standard normal; uses one Box–Muller pair per call (the twin is dropped so that the
  // sequence depends on the call count only).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace parallax::sim
