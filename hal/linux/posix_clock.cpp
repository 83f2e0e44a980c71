#include "hal/linux/posix_clock.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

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

bool PosixClock::sleep_until_ns_or_event(TimeNs deadline_ns, const Event& event,
                                         std::uint32_t seen) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  auto* word = const_cast<std::uint32_t*>(reinterpret_cast<const std::uint32_t*>(&event.word()));
  // Each pass ends at the deadline, a signal, or a spurious or EINTR wake-up; bounded like
  // sleep_until_ns, then an early return the deadline monitor sees.
  for (int attempt = 0; attempt < 16; ++attempt) {
    if (event.sequence() != seen || now_ns() >= deadline_ns) return true;
    syscall(SYS_futex, word, FUTEX_WAIT_BITSET_PRIVATE, seen, &ts, nullptr, FUTEX_BITSET_MATCH_ANY);
  }
  return true;
}

}  // namespace hal::linux_backend
