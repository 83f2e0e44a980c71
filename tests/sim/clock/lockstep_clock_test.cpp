// LockstepClock: time moves only when the simulator says so; sleepers wake exactly at
// their deadline; the idle handshake lets a simulator step tasks deterministically.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "sim_hal/clock/lockstep_clock.hpp"

namespace parallax::sim {
namespace {

constexpr hal::TimeNs kRealWait = 5 * hal::kNsPerS;  // generous: a loaded CI host
constexpr hal::TimeNs kMs = hal::kNsPerMs;

TEST(LockstepClock, TimeMovesOnlyForwardAndOnlyWhenAdvanced) {
  LockstepClock c(5 * kMs);
  EXPECT_EQ(c.now_ns(), 5 * kMs);
  EXPECT_TRUE(c.advance_to(7 * kMs));
  EXPECT_TRUE(c.advance_by(3 * kMs));
  EXPECT_EQ(c.now_ns(), 10 * kMs);
  EXPECT_FALSE(c.advance_to(9 * kMs));  // never backwards
  EXPECT_EQ(c.now_ns(), 10 * kMs);
  EXPECT_TRUE(c.sleep_until_ns(10 * kMs));  // due already: returns at once
  EXPECT_TRUE(c.sleep_until_ns(0));
}

TEST(LockstepClock, SleeperWakesExactlyWhenTimeReachesItsDeadline) {
  LockstepClock c;
  std::atomic<bool> woke{false};
  std::atomic<hal::TimeNs> woke_at{-1};
  std::thread sleeper([&] {
    const bool ok = c.sleep_until_ns(100 * kMs);
    woke_at = c.now_ns();
    woke = ok;
  });
  ASSERT_TRUE(c.wait_until_idle(1, kRealWait));
  EXPECT_EQ(c.earliest_deadline_ns(), 100 * kMs);
  c.advance_to(99 * kMs);
  // Still idle after the advance: the deadline is not reached, the thread keeps sleeping.
  ASSERT_TRUE(c.wait_until_idle(1, kRealWait));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(woke);
  EXPECT_EQ(c.idle_sleepers(), 1U);
  c.advance_to(100 * kMs);
  EXPECT_EQ(c.idle_sleepers(), 0U);  // due at once, even before the thread has run
  sleeper.join();
  EXPECT_TRUE(woke);
  EXPECT_EQ(woke_at, 100 * kMs);
  EXPECT_EQ(c.earliest_deadline_ns(), LockstepClock::kNoDeadline);
}

TEST(LockstepClock, AdvancingPastSeveralDeadlinesWakesAllDueSleepers) {
  LockstepClock c;
  std::atomic<int> awake{0};
  std::vector<std::thread> threads;
  for (int i = 1; i <= 3; ++i) {
    threads.emplace_back([&c, &awake, i] {
      if (c.sleep_until_ns(i * 10 * kMs)) ++awake;
    });
  }
  ASSERT_TRUE(c.wait_until_idle(3, kRealWait));
  EXPECT_EQ(c.earliest_deadline_ns(), 10 * kMs);
  c.advance_to(25 * kMs);
  EXPECT_EQ(c.idle_sleepers(), 1U);
  EXPECT_EQ(c.earliest_deadline_ns(), 30 * kMs);
  threads[0].join();
  threads[1].join();
  EXPECT_EQ(awake, 2);
  c.advance_to(30 * kMs);
  threads[2].join();
  EXPECT_EQ(awake, 3);
}

// The handshake a simulator (or a cross-process link) runs: advance to the next deadline,
// wait until the task sleeps again, repeat. The task sees exactly its periodic instants,
// however slow the host.
TEST(LockstepClock, PeriodicTaskSteppedByHandshakeSeesExactInstants) {
  LockstepClock c;
  std::vector<hal::TimeNs> seen;
  std::thread task([&] {
    hal::TimeNs deadline = 0;
    for (int i = 0; i < 10; ++i) {
      if (!c.sleep_until_ns(deadline)) return;
      seen.push_back(c.now_ns());
      std::this_thread::sleep_for(std::chrono::microseconds(200));  // "work"
      deadline += 10 * kMs;
    }
    c.sleep_until_ns(deadline);  // parks until shutdown
  });
  // The instant 0 is due at once; 9 advances give the other nine.
  bool idle = true;
  for (int i = 0; i < 9 && idle; ++i) {
    idle = c.wait_until_idle(1, kRealWait);
    c.advance_to(c.earliest_deadline_ns());
  }
  EXPECT_TRUE(idle && c.wait_until_idle(1, kRealWait));
  EXPECT_EQ(c.earliest_deadline_ns(), 100 * kMs);  // parked on its 11th deadline
  c.shutdown();
  task.join();
  ASSERT_EQ(seen.size(), 10U);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i], static_cast<hal::TimeNs>(i) * 10 * kMs);
  }
}

TEST(LockstepClock, ShutdownReleasesSleepersWithFalse) {
  LockstepClock c;
  std::atomic<int> result{-1};
  std::thread sleeper([&] { result = c.sleep_until_ns(hal::kNsPerS) ? 1 : 0; });
  ASSERT_TRUE(c.wait_until_idle(1, kRealWait));
  c.shutdown();
  sleeper.join();
  EXPECT_EQ(result, 0);
  EXPECT_EQ(c.now_ns(), 0);  // shutdown does not move time
  EXPECT_TRUE(c.is_shut_down());
  EXPECT_FALSE(c.sleep_until_ns(0));  // later sleeps return false at once, due or not
  EXPECT_FALSE(c.sleep_until_ns(hal::kNsPerS));
  EXPECT_FALSE(c.wait_until_idle(1, kRealWait));
}

TEST(LockstepClock, WaitUntilIdleTimesOutInRealTime) {
  LockstepClock c;
  EXPECT_FALSE(c.wait_until_idle(1, 10 * kMs));  // nobody is sleeping
  EXPECT_TRUE(c.wait_until_idle(0, 0));
}

}  // namespace
}  // namespace parallax::sim
