// Simulated time owned by the simulator (PX4-style lockstep). The firmware's tasks sleep on
// it through hal::Clock; the simulator moves time forward with advance_to()/advance_by()
// and then waits until every task is asleep again (wait_until_idle) before the next step,
// so a run does not depend on how fast the host is.
//
// Driving it from a handshake (one process for the simulator, another for the firmware):
// the firmware process owns a LockstepClock; its link thread receives "advance to t",
// calls advance_to(t), then wait_until_idle(n_tasks, ...) and answers "idle, next deadline
// = earliest_deadline_ns()". The simulator can then jump straight to that deadline.
//
// Thread-safe. now_ns() is one atomic load; the rest takes a mutex. Sleepers are tracked
// in a fixed table (kMaxSleepers); more concurrent sleepers still sleep and wake
// correctly but are not counted as idle and their deadlines are not reported.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <limits>
#include <mutex>

#include "hal/clock.hpp"

namespace parallax::sim {

class LockstepClock final : public hal::Clock {
 public:
  static constexpr std::size_t kMaxSleepers = 32;
  static constexpr hal::TimeNs kNoDeadline = std::numeric_limits<hal::TimeNs>::max();

  explicit LockstepClock(hal::TimeNs start_ns = 0) : now_ns_(start_ns) {}

  // --- hal::Clock (firmware side) ---
  [[nodiscard]] hal::TimeNs now_ns() const override {
    return now_ns_.load(std::memory_order_acquire);
  }
  // Blocks until the simulator has advanced time to deadline_ns. False once shut down.
  bool sleep_until_ns(hal::TimeNs deadline_ns) override;

  // --- simulator side ---
  // Moves time to t_ns and wakes every sleeper whose deadline is reached. Time never goes
  // back: a t_ns before now is refused (false).
  bool advance_to(hal::TimeNs t_ns);
  bool advance_by(hal::TimeNs dt_ns) { return advance_to(now_ns() + dt_ns); }
  // Waits (in real time, at most real_timeout_ns) until at least `sleepers` threads are
  // asleep on a deadline still in the future, i.e. done with the present instant.
  bool wait_until_idle(std::size_t sleepers, hal::TimeNs real_timeout_ns);
  // Number of threads asleep on a future deadline.
  [[nodiscard]] std::size_t idle_sleepers() const;
  // Earliest future deadline among the sleepers, kNoDeadline when none.
  [[nodiscard]] hal::TimeNs earliest_deadline_ns() const;
  // Releases every sleeper (they return false) and makes later sleeps return false at once.
  void shutdown();
  [[nodiscard]] bool is_shut_down() const;

 private:
  struct Sleeper {
    bool active = false;
    hal::TimeNs deadline_ns = 0;
  };

  [[nodiscard]] std::size_t idle_locked() const;

  std::atomic<hal::TimeNs> now_ns_;
  mutable std::mutex mutex_;
  std::condition_variable time_moved_;    // sleepers wait on it
  std::condition_variable sleeper_came_;  // wait_until_idle waits on it
  std::array<Sleeper, kMaxSleepers> sleepers_{};
  bool shut_down_ = false;
};

}  // namespace parallax::sim
