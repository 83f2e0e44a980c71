// Small integer hashes for procedural textures and noise: deterministic across platforms
// and builds (pure integer arithmetic), so the same seed renders the same bytes.
#pragma once

#include <cstdint>

namespace parallax::sim {

// SplitMix64 finaliser: a good 64-bit mix, used to derive independent streams from a seed.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Hash of a 2D integer lattice point under a seed, for per-tile / per-cell values.
constexpr std::uint32_t hash2(std::uint32_t seed, std::int32_t i, std::int32_t j) {
  std::uint32_t h = seed ^ (static_cast<std::uint32_t>(i) * 0x8da6b343U) ^
                    (static_cast<std::uint32_t>(j) * 0xd8163841U);
  h ^= h >> 16;
  h *= 0x7feb352dU;
  h ^= h >> 15;
  h *= 0x846ca68bU;
  h ^= h >> 16;
  return h;
}

// Uniform in [0, 1) from the top 24 bits.
constexpr float unit_float(std::uint32_t h) {
  return static_cast<float>(h >> 8) * 0x1p-24f;
}

}  // namespace parallax::sim
