// The firmware's lockstep clock never waits forever: a simulator that stops advancing time,
// dies, or ends the run is reported as a lost clock with the reason.
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>

#include "hal/sim_link/lockstep_client.hpp"
#include "sim_hal/lockstep/lockstep_channel.hpp"

namespace parallax::sim {
namespace {

using hal::sim_link::LockstepClient;
using hal::sim_link::LockstepClientOptions;

std::string name(const char* tag) {
  return "loss-" + std::to_string(getpid()) + tag;
}

TEST(LockstepClientLoss, StalledSimulatorIsReportedAfterTheTimeout) {
  LockstepServer server(name("s"));
  ASSERT_TRUE(server.valid()) << server.error();
  LockstepClientOptions o;
  o.stall_timeout_ns = 50 * hal::kNsPerMs;
  LockstepClient clock(name("s"), o);
  ASSERT_TRUE(clock.valid()) << clock.error();
  server.publish_time(0);
  EXPECT_FALSE(clock.sleep_until_ns(10 * hal::kNsPerMs));  // time never advances
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kStalled);
  EXPECT_FALSE(clock.sleep_until_ns(20 * hal::kNsPerMs));  // stays lost
}

TEST(LockstepClientLoss, OrderlyShutdownIsNotAStall) {
  LockstepServer server(name("d"));
  LockstepClient clock(name("d"));
  ASSERT_TRUE(clock.valid()) << clock.error();
  server.shutdown();
  EXPECT_FALSE(clock.sleep_until_ns(10 * hal::kNsPerMs));
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kShutdown);
}

TEST(LockstepClientLoss, DeadSimulatorProcessIsReportedWithoutWaitingForTheTimeout) {
  const std::string n = name("k");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t sim = fork();
  if (sim == 0) {  // a simulator that creates the channel, then hangs until killed
    close(ready[0]);
    LockstepServer server(n);
    server.publish_time(0);
    (void)!write(ready[1], "x", 1);
    pause();
    _exit(0);
  }
  close(ready[1]);
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  LockstepClientOptions o;
  o.stall_timeout_ns = 60 * hal::kNsPerS;  // far longer than the test may take
  LockstepClient clock(n, o);
  ASSERT_TRUE(clock.valid()) << clock.error();
  kill(sim, SIGKILL);
  int status = 0;
  waitpid(sim, &status, 0);  // reaped: its pid no longer exists
  shm_unlink(("/" + hal::sim_link::lockstep_shm_name(n)).c_str());  // it cannot any more
  EXPECT_FALSE(clock.sleep_until_ns(10 * hal::kNsPerMs));
  EXPECT_EQ(clock.loss(), hal::ClockLoss::kSourceGone);
}

}  // namespace
}  // namespace parallax::sim
