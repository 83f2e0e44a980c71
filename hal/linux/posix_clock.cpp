#include "hal/linux/posix_clock.hpp"

#include <cerrno>
#include <ctime>

namespace hal::linux_backend {

TimeNs PosixClock::now_ns() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

bool PosixClock::sleep_until_ns(TimeNs deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  // A signal interrupts the sleep; the absolute deadline makes a retry exact. Bounded so a
  // signal storm cannot trap the caller: after that it returns early and the task's
  // deadline monitor sees the overrun.
  for (int attempt = 0; attempt < 16; ++attempt) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc != EINTR) return true;
  }
  return true;
}

}  // namespace hal::linux_backend
