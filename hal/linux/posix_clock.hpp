// CLOCK_MONOTONIC with absolute-deadline sleeps (clock_nanosleep TIMER_ABSTIME), so that a
// periodic task's phase does not drift with the time it spends working.
#pragma once

#include "hal/clock.hpp"

namespace hal::linux_backend {

class PosixClock final : public Clock {
 public:
  [[nodiscard]] TimeNs now_ns() const override;
  bool sleep_until_ns(TimeNs deadline_ns) override;
  // A futex wait with the absolute CLOCK_MONOTONIC deadline (FUTEX_WAIT_BITSET).
  bool sleep_until_ns_or_event(TimeNs deadline_ns, const Event& event, std::uint32_t seen) override;
};

}  // namespace hal::linux_backend
