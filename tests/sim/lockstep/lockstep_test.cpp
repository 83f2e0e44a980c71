// The cross-process lockstep handshake: a firmware in another process running a 10 ms
// task sees exactly its deadlines as time, and the simulator never runs ahead of it.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>

#include "hal/sim_link/lockstep_client.hpp"
#include "hal/sim_link/shared_memory.hpp"
#include "sim_hal/lockstep/lockstep_channel.hpp"

namespace parallax::sim {
namespace {

using hal::sim_link::lockstep_shm_name;
using hal::sim_link::LockstepClient;
namespace ipc = hal::sim_link;

std::string name() {
  return "test-" + std::to_string(getpid());
}

TEST(Lockstep, FirmwareInAnotherProcessRunsExactlyAtItsDeadlines) {
  const std::string n = name();
  LockstepServer server(n);
  ASSERT_TRUE(server.valid()) << server.error();
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t child = fork();
  if (child == 0) {
    close(pipefd[0]);
    LockstepClient clock(n);
    if (!clock.valid()) _exit(2);
    // A 10 ms periodic task: records the time it woke at, each cycle.
    int late = 0;
    int cycles = 0;
    for (hal::TimeNs deadline = 10 * hal::kNsPerMs;; deadline += 10 * hal::kNsPerMs) {
      if (!clock.sleep_until_ns(deadline)) break;
      if (clock.now_ns() != deadline) ++late;
      ++cycles;
      usleep(2000);  // "work" that takes real time: the simulator must wait for it
    }
    char msg[64];
    const int len = std::snprintf(msg, sizeof(msg), "%d %d", cycles, late);
    (void)!write(pipefd[1], msg, static_cast<std::size_t>(len));
    _exit(0);
  }
  close(pipefd[1]);
  ASSERT_TRUE(server.wait_for_attach(5 * hal::kNsPerS));
  for (hal::TimeNs t = 0; t <= 200 * hal::kNsPerMs; t += hal::kNsPerMs) {
    server.publish_time(t);
    ASSERT_TRUE(server.wait_for_firmware(t, 5 * hal::kNsPerS)) << "at " << t;
  }
  server.shutdown();
  char buf[64] = {};
  ASSERT_GT(read(pipefd[0], buf, sizeof(buf) - 1), 0);
  int status = 0;
  waitpid(child, &status, 0);
  int cycles = 0;
  int late = 0;
  ASSERT_EQ(std::sscanf(buf, "%d %d", &cycles, &late), 2);
  EXPECT_EQ(cycles, 20);  // deadlines 10..200 ms
  EXPECT_EQ(late, 0);     // it woke exactly at its deadlines: time never ran ahead
  EXPECT_EQ(server.firmware_steps(), 21U);
}

TEST(Lockstep, HungFirmwareIsReportedNotWaitedForForever) {
  const std::string n = name() + "h";
  LockstepServer server(n);
  LockstepClient clock(n);  // attached and due, but never goes to sleep
  ASSERT_TRUE(clock.valid());
  server.publish_time(0);
  EXPECT_FALSE(server.wait_for_firmware(0, 100 * hal::kNsPerMs));
}

TEST(Lockstep, WrongBlockIsRefused) {
  std::string err;
  auto bogus = ipc::SharedMemory::create(lockstep_shm_name(name() + "b"), 4096, err);
  ASSERT_TRUE(bogus.valid()) << err;
  LockstepClient clock(name() + "b");
  EXPECT_FALSE(clock.valid());
  EXPECT_NE(clock.error().find("magic"), std::string::npos);
  EXPECT_FALSE(clock.sleep_until_ns(1));
  LockstepClient none(name() + "none");
  EXPECT_FALSE(none.valid());
}

}  // namespace
}  // namespace parallax::sim
