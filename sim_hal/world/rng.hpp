// A small deterministic random generator for world generation.
//
// std::uniform_real_distribution and friends are not specified bit-for-bit, so the same
// seed could give a different world with another standard library. This generator
// (SplitMix64 seeding + xoshiro256**) and its distributions are fully defined here, so
// "random:42" is the same world on every machine and compiler.
#pragma once

#include <cstdint>

namespace parallax::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (std::uint64_t& s : s_)
      s = splitmix64(x);
  }

  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform integer in [0, n); n > 0. The modulo bias is below 2^-40 for the small n
  // used here, which does not matter for world generation.
  std::uint64_t below(std::uint64_t n) { return next_u64() % n; }

  bool chance(double p) { return uniform() < p; }

  // Derives an independent stream, e.g. one per obstacle, so that changing how many
  // numbers one obstacle draws does not shift every later obstacle.
  static std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
    std::uint64_t x = a ^ (b + 0x9E3779B97F4A7C15ull + (a << 6) + (a >> 2));
    return splitmix64(x);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  std::uint64_t s_[4];
};

}  // namespace parallax::sim
