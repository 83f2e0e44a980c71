// Simulated time that follows the host's CLOCK_MONOTONIC: zero when the clock is made, and
// optionally faster or slower than real time (speed 2 = twice as fast). For interactive
// runs and for the firmware against a free-running simulator; lockstep runs use
// LockstepClock instead.
//
// shutdown() wakes every sleeper (they return false), so a program can stop its tasks
// without waiting out their periods.
#pragma once

#include <condition_variable>
#include <mutex>

#include "hal/clock.hpp"

namespace parallax::sim {

class RealtimeClock final : public hal::Clock {
 public:
  // speed must be > 0; anything else is taken as 1.
  explicit RealtimeClock(double speed = 1.0);

  [[nodiscard]] hal::TimeNs now_ns() const override;
  bool sleep_until_ns(hal::TimeNs deadline_ns) override;

  void shutdown();
  [[nodiscard]] bool is_shut_down() const;
  [[nodiscard]] double speed() const { return speed_; }

  // CLOCK_MONOTONIC now, and the monotonic instant at which this clock reads sim_ns.
  static hal::TimeNs monotonic_ns();
  [[nodiscard]] hal::TimeNs monotonic_at(hal::TimeNs sim_ns) const;

 private:
  double speed_;
  hal::TimeNs start_mono_ns_;
  mutable std::mutex mutex_;
  std::condition_variable stop_;
  bool shut_down_ = false;
};

}  // namespace parallax::sim
