#include "sim_hal/clock/lockstep_clock.hpp"

#include <chrono>

namespace parallax::sim {

bool LockstepClock::sleep_until_ns(hal::TimeNs deadline_ns) {
  std::unique_lock lock(mutex_);
  if (shut_down_) return false;
  if (now_ns() >= deadline_ns) return true;
  Sleeper* slot = nullptr;
  for (Sleeper& s : sleepers_) {
    if (!s.active) {
      slot = &s;
      break;
    }
  }
  if (slot != nullptr) *slot = {true, deadline_ns};
  sleeper_came_.notify_all();
  time_moved_.wait(lock, [&] { return shut_down_ || now_ns() >= deadline_ns; });
  if (slot != nullptr) slot->active = false;
  return !shut_down_;
}

bool LockstepClock::advance_to(hal::TimeNs t_ns) {
  {
    std::lock_guard lock(mutex_);
    if (t_ns < now_ns()) return false;
    // Under the mutex: a sleeper that has checked the time but not yet started waiting
    // cannot miss this change.
    now_ns_.store(t_ns, std::memory_order_release);
  }
  time_moved_.notify_all();
  return true;
}

std::size_t LockstepClock::idle_locked() const {
  const hal::TimeNs now = now_ns();
  std::size_t n = 0;
  for (const Sleeper& s : sleepers_) {
    if (s.active && s.deadline_ns > now) ++n;
  }
  return n;
}

bool LockstepClock::wait_until_idle(std::size_t sleepers, hal::TimeNs real_timeout_ns) {
  std::unique_lock lock(mutex_);
  return sleeper_came_.wait_for(lock, std::chrono::nanoseconds(real_timeout_ns), [&] {
    return shut_down_ || idle_locked() >= sleepers;
  }) && !shut_down_;
}

std::size_t LockstepClock::idle_sleepers() const {
  std::lock_guard lock(mutex_);
  return idle_locked();
}

hal::TimeNs LockstepClock::earliest_deadline_ns() const {
  std::lock_guard lock(mutex_);
  const hal::TimeNs now = now_ns();
  hal::TimeNs earliest = kNoDeadline;
  for (const Sleeper& s : sleepers_) {
    if (s.active && s.deadline_ns > now && s.deadline_ns < earliest) earliest = s.deadline_ns;
  }
  return earliest;
}

void LockstepClock::shutdown() {
  {
    std::lock_guard lock(mutex_);
    shut_down_ = true;
  }
  time_moved_.notify_all();
  sleeper_came_.notify_all();
}

bool LockstepClock::is_shut_down() const {
  std::lock_guard lock(mutex_);
  return shut_down_;
}

}  // namespace parallax::sim
