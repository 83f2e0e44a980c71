#include "sim_hal/motor/speed_estimator.hpp"

#include <numbers>

namespace parallax::sim {

EncoderSpeedEstimator::EncoderSpeedEstimator(std::int32_t ticks_per_rev, hal::TimeNs window_ns)
    : rad_per_tick_(2.0 * std::numbers::pi / static_cast<double>(ticks_per_rev)),
      window_ns_(window_ns) {}

double EncoderSpeedEstimator::update(hal::TimeNs now_ns, std::int32_t ticks) {
  ring_[head_] = {now_ns, ticks};
  head_ = (head_ + 1) % kCapacity;
  if (count_ < kCapacity) ++count_;
  // Walk back from the newest to the oldest sample still inside the window.
  const Sample* base = nullptr;
  for (std::size_t age = 1; age < count_; ++age) {
    const Sample& s = ring_[(head_ + kCapacity - 1 - age) % kCapacity];
    if (now_ns - s.t_ns > window_ns_) break;
    base = &s;
  }
  if (base != nullptr && now_ns > base->t_ns) {
    // Difference in uint32 so that a counter wrap gives the right small step.
    const auto delta = static_cast<std::int32_t>(static_cast<std::uint32_t>(ticks) -
                                                 static_cast<std::uint32_t>(base->ticks));
    omega_rad_s_ = static_cast<double>(delta) * rad_per_tick_ /
                   (static_cast<double>(now_ns - base->t_ns) * 1e-9);
  }
  return omega_rad_s_;
}

void EncoderSpeedEstimator::reset() {
  head_ = 0;
  count_ = 0;
  omega_rad_s_ = 0.0;
}

}  // namespace parallax::sim
