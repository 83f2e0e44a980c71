// A restarted simulator: the firmware's lockstep clock, lost when the first simulator
// died, re-attaches to the second one and keeps the firmware's time monotonic; it never
// takes the dead simulator's leftover block for a new one, and an orderly end is final.
#include <sys/mman.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>
#include <thread>

#include "hal/sim_link/lockstep_client.hpp"
#include "sim_hal/lockstep/lockstep_channel.hpp"
#include "tests/sim/lockstep/simulator_process.hpp"
#include "tests/sim/shm_test_util.hpp"

namespace parallax::sim {
namespace {

using hal::sim_link::LockstepClient;
using hal::sim_link::LockstepClientOptions;
constexpr hal::TimeNs kMs = hal::kNsPerMs;

std::string name(const char* tag) {
  return test::unique_shm_name("reat-", tag);
}

using test::kill_and_reap;
using test::start_simulator;

TEST(LockstepReattach, FollowsARestartedSimulatorWithMonotonicTime) {
  const std::string n = name("r");
  const pid_t first = start_simulator(n, 40 * kMs);
  ASSERT_GT(first, 0);
  LockstepClientOptions o;
  o.stall_timeout_ns = 60 * hal::kNsPerS;
  LockstepClient clock(n, o);
  ASSERT_TRUE(clock.valid()) << clock.error();
  EXPECT_EQ(clock.now_ns(), 40 * kMs);
  kill_and_reap(first);  // its block stays behind, as a SIGKILLed simulator's does
  EXPECT_FALSE(clock.sleep_until_ns(50 * kMs));
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kSourceGone);

  // Only the dead simulator's block is there: not taken for a new one.
  EXPECT_FALSE(clock.reattach(50 * kMs));
  EXPECT_EQ(clock.reattachments(), 0U);
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kSourceGone);

  LockstepServer second(n);  // this process: a live pid; its time starts again at 0
  ASSERT_TRUE(second.valid()) << second.error();
  second.publish_time(0);
  ASSERT_TRUE(clock.reattach(2 * hal::kNsPerS));
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kNone);
  EXPECT_EQ(clock.reattachments(), 1U);
  EXPECT_TRUE(second.firmware_attached());
  EXPECT_EQ(clock.now_ns(), 40 * kMs);  // goes on from where it stopped, never back
  EXPECT_EQ(clock.offset_ns(), 40 * kMs);
  second.publish_time(10 * kMs);
  EXPECT_EQ(clock.now_ns(), 50 * kMs);
  EXPECT_TRUE(clock.sleep_until_ns(50 * kMs));  // due: simulated 10 ms = firmware 50 ms
  // The simulator sees the firmware's next deadline (60 ms) on its own time base (20 ms).
  bool woke = false;
  std::thread fw([&] { woke = clock.sleep_until_ns(60 * kMs); });
  EXPECT_TRUE(second.wait_for_firmware(10 * kMs, 2 * hal::kNsPerS));  // asleep, due later
  second.publish_time(15 * kMs);
  EXPECT_TRUE(second.wait_for_firmware(15 * kMs, 2 * hal::kNsPerS));  // still asleep
  second.publish_time(20 * kMs);
  fw.join();
  EXPECT_TRUE(woke);
  EXPECT_EQ(clock.now_ns(), 60 * kMs);

  second.shutdown();  // an orderly end is final
  EXPECT_FALSE(clock.sleep_until_ns(60 * kMs));
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kShutdown);
  EXPECT_FALSE(clock.reattach(10 * kMs));
}

TEST(LockstepReattach, NothingToDoWhileTheClockRuns) {
  const std::string n = name("n");
  LockstepServer server(n);
  LockstepClient clock(n);
  ASSERT_TRUE(clock.valid()) << clock.error();
  EXPECT_FALSE(clock.reattach(10 * kMs));
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kNone);
  EXPECT_EQ(clock.reattachments(), 0U);
}

}  // namespace
}  // namespace parallax::sim
