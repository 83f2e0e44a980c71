// The firmware's only notion of time. Every periodic task is paced by sleep_until_ns() on
// this interface, so a simulated clock that owns time (lockstep) makes a whole run
// deterministic, and a POSIX clock makes it real.
#pragma once

#include <cstdint>

#include "hal/event.hpp"

namespace hal {

// Monotonic nanoseconds since an arbitrary epoch (boot, or simulation start).
using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerUs = 1'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kNsPerS = 1'000'000'000;

class Clock {
 public:
  virtual ~Clock() = default;

  // Current monotonic time. Never goes backwards.
  [[nodiscard]] virtual TimeNs now_ns() const = 0;

  // Blocks until now_ns() >= deadline_ns. Returns at once when the deadline has passed.
  // Returns false when the clock was shut down (a simulator that went away), which the
  // caller treats like a stopped system, not as a spurious wake-up.
  virtual bool sleep_until_ns(TimeNs deadline_ns) = 0;

  // As sleep_until_ns, but returns (true) as soon as `event` has been signalled since its
  // sequence was `seen` (read before the caller decided to sleep, so no signal is lost).
  // A clock that cannot wait on events just sleeps to the deadline: the lockstep clock,
  // whose single-threaded cyclic executive never asks.
  virtual bool sleep_until_ns_or_event(TimeNs deadline_ns, const Event& event, std::uint32_t seen) {
    (void)event;
    (void)seen;
    return sleep_until_ns(deadline_ns);
  }
};

}  // namespace hal
