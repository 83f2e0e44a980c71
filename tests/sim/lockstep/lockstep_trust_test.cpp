// The lockstep block is opened only when it is this user's segment with mode 0600, at
// attach and at re-attach alike: another local user cannot plant a block that the
// firmware takes for its simulator's.
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <string>

#include "hal/sim_link/lockstep_client.hpp"
#include "hal/sim_link/shared_memory.hpp"
#include "sim_hal/lockstep/lockstep_channel.hpp"
#include "tests/sim/lockstep/simulator_process.hpp"
#include "tests/sim/shm_test_util.hpp"

namespace parallax::sim {
namespace {

namespace ipc = hal::sim_link;
using hal::sim_link::lockstep_shm_name;
using hal::sim_link::LockstepClient;
using hal::sim_link::LockstepClientOptions;
constexpr hal::TimeNs kMs = hal::kNsPerMs;

std::string name(const char* tag) {
  return test::unique_shm_name("ltrust-", tag);
}

std::string dev_shm(const std::string& n) {
  return "/dev/shm/" + lockstep_shm_name(n);
}

TEST(LockstepTrust, RefusesABlockOtherUsersCanReach) {
  const std::string n = name("m");
  LockstepServer server(n);
  ASSERT_TRUE(server.valid()) << server.error();
  struct stat st {};
  ASSERT_EQ(stat(dev_shm(n).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600U) << "the simulator creates its block 0600";
  for (const mode_t mode : {0644, 0660, 0666, 0606}) {
    ASSERT_EQ(chmod(dev_shm(n).c_str(), mode), 0);
    LockstepClient clock(n);
    EXPECT_FALSE(clock.valid()) << "mode " << std::oct << mode;
    EXPECT_NE(clock.error().find("mode is not 0600"), std::string::npos) << clock.error();
    EXPECT_FALSE(server.firmware_attached());  // refused before touching the block
  }
  ASSERT_EQ(chmod(dev_shm(n).c_str(), 0600), 0);
  LockstepClient clock(n);
  EXPECT_TRUE(clock.valid()) << clock.error();
}

TEST(LockstepTrust, RefusesABlockOfAnotherUser) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to give the block to another user";
  const std::string n = name("u");
  LockstepServer server(n);
  ASSERT_TRUE(server.valid()) << server.error();
  ASSERT_EQ(chown(dev_shm(n).c_str(), 65534, 65534), 0);
  LockstepClient clock(n);
  EXPECT_FALSE(clock.valid());
  EXPECT_NE(clock.error().find("owned by another user"), std::string::npos) << clock.error();
}

using test::kill_and_reap;
using test::start_simulator;

TEST(LockstepTrust, ReattachIgnoresABlockOtherUsersCanReach) {
  const std::string n = name("r");
  const pid_t first = start_simulator(n, 40 * kMs);
  ASSERT_GT(first, 0);
  LockstepClientOptions o;
  o.stall_timeout_ns = 60 * hal::kNsPerS;
  LockstepClient clock(n, o);
  ASSERT_TRUE(clock.valid()) << clock.error();
  kill_and_reap(first);
  EXPECT_FALSE(clock.sleep_until_ns(50 * kMs));
  ASSERT_EQ(clock.loss(), hal::ClockLoss::kSourceGone);

  LockstepServer second(n);  // a live simulator's block, but readable by everyone
  ASSERT_TRUE(second.valid()) << second.error();
  second.publish_time(0);
  ASSERT_EQ(chmod(dev_shm(n).c_str(), 0644), 0);
  EXPECT_FALSE(clock.reattach(100 * kMs));
  EXPECT_EQ(clock.reattachments(), 0U);
  EXPECT_FALSE(second.firmware_attached());

  ASSERT_EQ(chmod(dev_shm(n).c_str(), 0600), 0);
  ASSERT_TRUE(clock.reattach(2 * hal::kNsPerS));
  EXPECT_EQ(clock.reattachments(), 1U);
  EXPECT_TRUE(second.firmware_attached());
}

TEST(LockstepTrust, RefusesABlockWithoutASimulatorPid) {
  const std::string n = name("p");
  LockstepServer server(n);
  ASSERT_TRUE(server.valid()) << server.error();
  std::string err;
  auto m = ipc::SharedMemory::open(lockstep_shm_name(n), ipc::ShmAccess::kReadWrite, err);
  ASSERT_TRUE(m.valid()) << err;
  auto* b = static_cast<ipc::LockstepBlock*>(m.data());
  for (const std::int32_t pid : {0, -1}) {
    b->sim_pid = pid;  // kill(0 or -1, 0) asks about whole groups of processes
    LockstepClient clock(n);
    EXPECT_FALSE(clock.valid()) << pid;
    EXPECT_NE(clock.error().find("not a process"), std::string::npos) << clock.error();
  }
}

}  // namespace
}  // namespace parallax::sim
