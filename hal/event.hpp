// A wake-up signal between two of the firmware's threads: one calls signal() (one atomic
// increment and, on Linux, one private futex wake: no lock, no allocation), another sleeps
// until a deadline or the next signal (Clock::sleep_until_ns_or_event). In realtime mode the
// control task sleeps on the decision event, so it acts on a new decision at once instead
// of at its next 10 ms release (end-to-end latency, firmware/exec/EXECUTIVE.md).
#pragma once

#include <atomic>
#include <cstdint>

namespace hal {

class Event {
 public:
  // Wakes every thread sleeping on the event.
  void signal();
  // Changes with every signal(): read it before deciding to sleep, pass it to the sleep.
  [[nodiscard]] std::uint32_t sequence() const { return seq_.load(std::memory_order_acquire); }
  // The futex word, for the clock backend that waits on it.
  [[nodiscard]] const std::atomic<std::uint32_t>& word() const { return seq_; }

 private:
  std::atomic<std::uint32_t> seq_{0};
};

static_assert(sizeof(std::atomic<std::uint32_t>) == 4 &&
                  std::atomic<std::uint32_t>::is_always_lock_free,
              "an event's word must be a plain lock-free 32-bit atomic (a futex)");

}  // namespace hal
