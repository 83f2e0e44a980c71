#include "sim_hal/clock/realtime_clock.hpp"

#include <chrono>
#include <cmath>
#include <ctime>

namespace parallax::sim {

RealtimeClock::RealtimeClock(double speed)
    : speed_(speed > 0.0 && std::isfinite(speed) ? speed : 1.0), start_mono_ns_(monotonic_ns()) {}

hal::TimeNs RealtimeClock::monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
}

hal::TimeNs RealtimeClock::now_ns() const {
  const hal::TimeNs real = monotonic_ns() - start_mono_ns_;
  // Integer path at speed 1 so that the common case is exact.
  if (speed_ == 1.0) return real;
  return static_cast<hal::TimeNs>(static_cast<double>(real) * speed_);
}

hal::TimeNs RealtimeClock::monotonic_at(hal::TimeNs sim_ns) const {
  if (speed_ == 1.0) return start_mono_ns_ + sim_ns;
  // Rounded up, so that a sleeper never wakes a nanosecond before its sim deadline.
  return start_mono_ns_ + static_cast<hal::TimeNs>(std::ceil(static_cast<double>(sim_ns) / speed_));
}

bool RealtimeClock::sleep_until_ns(hal::TimeNs deadline_ns) {
  // libstdc++'s steady_clock is CLOCK_MONOTONIC with its epoch, and its condition variable
  // waits on that clock (pthread_cond_clockwait), so the absolute deadline carries over and
  // the phase of a periodic task does not drift.
  const std::chrono::steady_clock::time_point wake{
      std::chrono::nanoseconds(monotonic_at(deadline_ns))};
  std::unique_lock lock(mutex_);
  while (!shut_down_ && now_ns() < deadline_ns) {
    stop_.wait_until(lock, wake);
  }
  return !shut_down_;
}

void RealtimeClock::shutdown() {
  {
    std::lock_guard lock(mutex_);
    shut_down_ = true;
  }
  stop_.notify_all();
}

bool RealtimeClock::is_shut_down() const {
  std::lock_guard lock(mutex_);
  return shut_down_;
}

}  // namespace parallax::sim
