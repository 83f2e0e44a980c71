#include "sim_hal/plant/encoder.hpp"

#include <cmath>
#include <numbers>

namespace parallax::sim {

Encoder::Encoder(std::int32_t ticks_per_rev, double noise_ticks, std::uint64_t seed)
    : ticks_per_rad_(static_cast<double>(ticks_per_rev) / (2.0 * std::numbers::pi)),
      noise_ticks_(noise_ticks),
      noise_(seed) {}

std::int32_t Encoder::sample(double angle_rad) {
  double ticks = angle_rad * ticks_per_rad_;
  if (noise_ticks_ > 0.0) ticks += noise_ticks_ * noise_.normal();
  // Through int64 and uint32 so that the count wraps modulo 2^32 instead of overflowing.
  const auto wide = static_cast<std::int64_t>(std::floor(ticks));
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(wide));
}

}  // namespace parallax::sim
