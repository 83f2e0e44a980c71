#include "sim_hal/render/sensor_noise.hpp"

#include <cmath>

#include "sim_hal/render/hash.hpp"

namespace parallax::sim {
namespace {

// Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
double inverse_normal_cdf(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - kLow) return -inverse_normal_cdf(1.0 - p);
  const double q = p - 0.5;
  const double r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace

SensorNoise::SensorNoise(double sigma_grey) : sigma_(sigma_grey > 0.0 ? sigma_grey : 0.0) {
  if (sigma_ == 0.0) return;
  table_.resize(kTableSize + kMaxLine);
  std::uint64_t h = 0x5eed5eedULL;
  for (std::size_t i = 0; i < kTableSize; ++i) {
    h = mix64(h);
    // 53 random bits → p in (0, 1), never 0 or 1.
    const double p = (static_cast<double>(h >> 11) + 0.5) * 0x1p-53;
    table_[i] = static_cast<float>(sigma_ * inverse_normal_cdf(p));
  }
  for (std::size_t i = 0; i < kMaxLine; ++i)
    table_[kTableSize + i] = table_[i];
}

void SensorNoise::start(std::uint64_t world_seed, std::uint64_t frame_index, Eye eye) {
  state_ = mix64(mix64(world_seed ^ 0x5e5e0f00ULL) ^ mix64(frame_index) ^
                 (eye == Eye::kLeft ? 0x1ULL : 0x2ULL));
  if (state_ == 0) state_ = 1;  // xorshift's one fixed point
}

}  // namespace parallax::sim
