// A hal::Clock whose time moves only when the test (or a task "executing") says so, and
// when the executive sleeps: sleep_until_ns(t) jumps to t. Single-threaded. It can be told
// to "shut down" after a number of sleeps, which is how a test ends a cyclic run the way
// the lockstep simulator does.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/clock.hpp"

namespace parallax::exec::testing {

class ManualClock final : public hal::Clock {
 public:
  static constexpr std::size_t kMaxLoggedSleeps = 256;

  explicit ManualClock(hal::TimeNs start_ns = 0) : now_ns_(start_ns) {}

  [[nodiscard]] hal::TimeNs now_ns() const override { return now_ns_; }

  bool sleep_until_ns(hal::TimeNs deadline_ns) override {
    if (shut_down_ || sleeps_ >= max_sleeps_) {
      shut_down_ = true;
      return false;
    }
    if (sleeps_ < kMaxLoggedSleeps) deadlines_[sleeps_] = deadline_ns;
    ++sleeps_;
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
    return true;
  }

  // "Executes" for dt: called from inside Runnable::run().
  void advance(hal::TimeNs dt_ns) { now_ns_ += dt_ns; }
  // The first n sleeps succeed; the next returns false (clock shut down).
  void shut_down_after(std::uint64_t n) { max_sleeps_ = n; }
  void shut_down() { shut_down_ = true; }
  // The clock came back (a re-attached simulator): n more sleeps succeed.
  void revive_for(std::uint64_t n) {
    shut_down_ = false;
    max_sleeps_ = sleeps_ + n;
  }

  [[nodiscard]] std::uint64_t sleeps() const { return sleeps_; }
  [[nodiscard]] hal::TimeNs deadline(std::size_t i) const { return deadlines_[i]; }

 private:
  hal::TimeNs now_ns_;
  std::uint64_t sleeps_ = 0;
  std::uint64_t max_sleeps_ = UINT64_MAX;
  bool shut_down_ = false;
  std::array<hal::TimeNs, kMaxLoggedSleeps> deadlines_{};
};

}  // namespace parallax::exec::testing
