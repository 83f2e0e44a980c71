// An incremental wheel encoder: the counter a motor controller reads. Quantised to whole
// ticks (floor, like an edge counter) and, optionally, with Gaussian edge jitter of
// `noise_ticks` (1σ) drawn per sample from a seeded generator, so runs repeat exactly.
// The counter is int32 and wraps like the hardware's; consumers take differences.
#pragma once

#include <cstdint>

#include "sim_hal/plant/seeded_normal.hpp"

namespace parallax::sim {

class Encoder {
 public:
  Encoder(std::int32_t ticks_per_rev, double noise_ticks, std::uint64_t seed);

  // The count for a wheel angle (radians, unwrapped since start).
  std::int32_t sample(double angle_rad);

  [[nodiscard]] double ticks_per_rad() const { return ticks_per_rad_; }

 private:
  double ticks_per_rad_;
  double noise_ticks_;
  SeededNormal noise_;
};

}  // namespace parallax::sim
