// Wheel speed from encoder counts, as a motor controller measures it: the count difference
// over a sliding window (default 10 ms) divided by its duration. A window, not the last
// sample pair, because at 1 kHz one tick of a 4096-tick encoder is 1.5 rad/s; over 10 ms it
// is 0.15 rad/s, at the price of ~half a window of lag. Fixed capacity, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/clock.hpp"

namespace parallax::sim {

class EncoderSpeedEstimator {
 public:
  static constexpr std::size_t kCapacity = 64;  // samples kept: 10 ms window up to 6.4 kHz

  EncoderSpeedEstimator(std::int32_t ticks_per_rev, hal::TimeNs window_ns);

  // Adds a sample and returns the new estimate (the previous one when no older sample is
  // available yet).
  double update(hal::TimeNs now_ns, std::int32_t ticks);
  [[nodiscard]] double omega_rad_s() const { return omega_rad_s_; }
  void reset();

 private:
  struct Sample {
    hal::TimeNs t_ns = 0;
    std::int32_t ticks = 0;
  };

  double rad_per_tick_;
  hal::TimeNs window_ns_;
  std::array<Sample, kCapacity> ring_{};
  std::size_t head_ = 0;  // next write position
  std::size_t count_ = 0;
  double omega_rad_s_ = 0.0;
};

}  // namespace parallax::sim
