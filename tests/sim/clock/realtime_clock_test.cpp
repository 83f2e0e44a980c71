// RealtimeClock: starts at zero, follows CLOCK_MONOTONIC at the chosen speed, and can be
// shut down under a sleeper.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "sim_hal/clock/realtime_clock.hpp"

namespace parallax::sim {
namespace {

constexpr hal::TimeNs kMs = hal::kNsPerMs;

TEST(RealtimeClock, StartsAtZeroAndIsMonotonic) {
  RealtimeClock c;
  const hal::TimeNs t0 = c.now_ns();
  EXPECT_GE(t0, 0);
  EXPECT_LT(t0, 50 * kMs);
  hal::TimeNs last = t0;
  for (int i = 0; i < 1000; ++i) {
    const hal::TimeNs t = c.now_ns();
    ASSERT_GE(t, last);
    last = t;
  }
}

TEST(RealtimeClock, SleepUntilReachesTheDeadline) {
  RealtimeClock c;
  const hal::TimeNs mono0 = RealtimeClock::monotonic_ns();
  EXPECT_TRUE(c.sleep_until_ns(20 * kMs));
  EXPECT_GE(c.now_ns(), 20 * kMs);
  EXPECT_GE(RealtimeClock::monotonic_ns() - mono0, 19 * kMs);
  EXPECT_TRUE(c.sleep_until_ns(0));  // past: at once
}

TEST(RealtimeClock, SpeedFactorScalesSimTime) {
  RealtimeClock c(10.0);
  const hal::TimeNs mono0 = RealtimeClock::monotonic_ns();
  EXPECT_TRUE(c.sleep_until_ns(200 * kMs));  // 20 ms of real time
  const hal::TimeNs real = RealtimeClock::monotonic_ns() - mono0;
  EXPECT_GE(c.now_ns(), 200 * kMs);
  EXPECT_GE(real, 19 * kMs);
  EXPECT_LT(real, 150 * kMs);                   // far less than 200 ms: the speed-up is real
  EXPECT_EQ(RealtimeClock(-1.0).speed(), 1.0);  // nonsense speeds fall back to 1
}

TEST(RealtimeClock, ShutdownWakesASleeperEarly) {
  RealtimeClock c;
  std::atomic<int> result{-1};
  const hal::TimeNs mono0 = RealtimeClock::monotonic_ns();
  std::thread sleeper([&] { result = c.sleep_until_ns(60 * hal::kNsPerS) ? 1 : 0; });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  c.shutdown();
  sleeper.join();
  EXPECT_EQ(result, 0);
  EXPECT_LT(RealtimeClock::monotonic_ns() - mono0, 5 * hal::kNsPerS);
  EXPECT_FALSE(c.sleep_until_ns(0));
}

}  // namespace
}  // namespace parallax::sim
