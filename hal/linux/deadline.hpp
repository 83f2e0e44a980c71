// A receive timeout as an absolute CLOCK_MONOTONIC deadline, so repeated waits inside one
// receive() call never extend it.
#pragma once

#include <poll.h>

#include <ctime>

#include "hal/clock.hpp"

namespace hal::linux_backend {

class Deadline {
 public:
  explicit Deadline(TimeNs timeout_ns) : end_ns_(mono_ns() + (timeout_ns > 0 ? timeout_ns : 0)) {}

  // Waits until fd is readable or the deadline passes. False on timeout.
  [[nodiscard]] bool wait_readable(int fd) const {
    const TimeNs left = end_ns_ - mono_ns();
    if (left <= 0) return false;
    timespec ts{static_cast<time_t>(left / kNsPerS), static_cast<long>(left % kNsPerS)};
    pollfd p{fd, POLLIN, 0};
    return ppoll(&p, 1, &ts, nullptr) > 0;
  }

  static TimeNs mono_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
  }

 private:
  TimeNs end_ns_;
};

}  // namespace hal::linux_backend
