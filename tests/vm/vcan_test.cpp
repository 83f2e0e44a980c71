// The SocketCAN suite, run inside the qemu VM on a real vcan0 (tools/parallax vcan-vm):
// the same transport conformance tests as the user-space bus, plus interoperability with
// can-utils (candump captures what we send byte for byte; canplayer replays our candump
// log and our receiver accepts every frame) and two of our nodes talking over vcan0.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/candump_writer.hpp"
#include "firmware/can/messages.hpp"
#include "firmware/can/secoc.hpp"
#include "hal/key_file.hpp"
#include "hal/linux/socketcan_bus.hpp"
#include "tests/support/bus_conformance.hpp"

namespace parallax::testing {
namespace {

namespace can = parallax::can;

std::string vcan_spec() {
  return "socketcan:vcan0";
}
INSTANTIATE_TEST_SUITE_P(SocketCan, BusConformance,
                         ::testing::Values(BusParam{"vcan0", &vcan_spec, true}), param_name);

std::string bin(const char* name) {
  const char* dir = std::getenv("PARALLAX_VM_BIN");
  return std::string(dir != nullptr ? dir : "/bin") + "/" + name;
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& stdout_path = "") {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!stdout_path.empty()) {
      std::FILE* f = std::freopen(stdout_path.c_str(), "w", stdout);
      if (f == nullptr) _exit(126);
    }
    std::vector<char*> args;
    for (const auto& a : argv)
      args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// "id#data" of every line of a candump log, without timestamps and interface.
std::vector<std::string> frames_of(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto sp = line.rfind(' ');
    if (sp != std::string::npos) out.push_back(line.substr(sp + 1));
  }
  return out;
}

TEST(VcanInterop, CandumpCapturesExactlyWhatOurLogSays) {
  const pid_t dump = spawn({bin("candump"), "-L", "vcan0"}, "/tmp/candump.log");
  usleep(300000);  // candump binds its socket
  hal::linux_backend::SocketCanBus bus("vcan0");
  ASSERT_TRUE(bus.is_open()) << bus.error();
  std::FILE* f = std::fopen("/tmp/ours.log", "w");
  ASSERT_NE(f, nullptr);
  {
    can::CandumpWriter ours(f, "vcan0");
    can::SecOcSender tx;  // unkeyed: the MAC stays zero; only the bytes matter here
    for (int i = 0; i < 30; ++i) {
      hal::CanFrame fr = can::encode(can::WheelCommand{0.05 * i, -0.05 * i, true});
      tx.protect(fr);
      ASSERT_EQ(bus.send(fr), hal::CanStatus::kOk);
      ours.write(static_cast<hal::TimeNs>(i) * 10 * hal::kNsPerMs, fr);
      usleep(2000);
    }
    can::EStop e{true, can::EStopReason::kOperator, 3};
    hal::CanFrame fe = can::encode(e);
    can::e2e_protect(fe, can::e2e_data_id(can::ids::kEStop), 0);
    ASSERT_EQ(bus.send(fe), hal::CanStatus::kOk);
    ours.write(400 * hal::kNsPerMs, fe);
  }
  std::fclose(f);
  usleep(300000);
  kill(dump, SIGINT);
  wait_exit(dump);
  const auto theirs = frames_of("/tmp/candump.log");
  const auto mine = frames_of("/tmp/ours.log");
  ASSERT_EQ(mine.size(), 31U);
  EXPECT_EQ(theirs, mine);
}

TEST(VcanInterop, CanplayerReplaysOurLogAndEveryFrameIsAccepted) {
  // Our log, with E2E-protected feedback frames, replayed by can-utils onto vcan0.
  std::FILE* f = std::fopen("/tmp/replay.log", "w");
  ASSERT_NE(f, nullptr);
  {
    can::CandumpWriter w(f, "vcan0");
    can::E2eSender tx(can::e2e_data_id(can::ids::kWheelFbLeft));
    for (int i = 0; i < 40; ++i) {
      hal::CanFrame fr = can::encode(can::WheelFeedback{100 * i, 2.0, {}}, can::Wheel::kLeft);
      tx.protect(fr);
      w.write(1000 * hal::kNsPerS + static_cast<hal::TimeNs>(i) * 5 * hal::kNsPerMs, fr);
    }
  }
  std::fclose(f);
  hal::linux_backend::SocketCanBus bus("vcan0");
  ASSERT_TRUE(bus.is_open()) << bus.error();
  const pid_t player = spawn({bin("canplayer"), "-I", "/tmp/replay.log"});
  can::CanInbox<1> inbox({can::ids::kWheelFbLeft});
  std::int32_t last_ticks = -1;
  for (int i = 0; i < 40; ++i) {
    hal::CanFrame r;
    ASSERT_EQ(bus.receive(r, 3 * hal::kNsPerS), hal::CanStatus::kOk) << "frame " << i;
    ASSERT_EQ(inbox.accept(r, i).verdict, can::RxVerdict::kAccepted) << "frame " << i;
    can::WheelFeedback fb;
    ASSERT_EQ(can::decode(r, can::Wheel::kLeft, fb), can::DecodeStatus::kOk);
    EXPECT_EQ(fb.encoder_ticks, 100 * i);
    last_ticks = fb.encoder_ticks;
  }
  EXPECT_EQ(wait_exit(player), 0);
  EXPECT_EQ(last_ticks, 3900);
  EXPECT_EQ(inbox.counters().e2e_rejected, 0U);
}

TEST(VcanInterop, TwoOfOurNodesTalkOverVcan0) {
  // A per-run WHEEL_CMD key for both nodes (firmware/can/SECOC.md), mode 0600.
  std::array<std::uint8_t, 16> key{};
  std::string err;
  ASSERT_TRUE(hal::random_key(key));
  ASSERT_EQ(hal::write_key_file("/tmp/vcan.key", key, err), hal::KeyFileStatus::kOk) << err;
  const pid_t wheels = spawn({bin("parallax-cannode"), "wheels", "--can", "socketcan:vcan0",
                              "--duration-s", "2.5", "--quiet", "--can-key", "/tmp/vcan.key"},
                             "/tmp/wheels.txt");
  usleep(200000);
  const pid_t ctl =
      spawn({bin("parallax-cannode"), "controller", "--can", "socketcan:vcan0", "--duration-s",
             "1.5", "--quiet", "--log", "/tmp/nodes.log", "--can-key", "/tmp/vcan.key"},
            "/tmp/controller.txt");
  const int rc = wait_exit(ctl);
  wait_exit(wheels);
  std::ifstream in("/tmp/controller.txt");
  std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::printf("%s", summary.c_str());
  EXPECT_EQ(rc, 0) << summary;
  EXPECT_NE(summary.find("rejected: e2e 0"), std::string::npos) << summary;
  std::ifstream w("/tmp/wheels.txt");
  const std::string wheels_summary((std::istreambuf_iterator<char>(w)),
                                   std::istreambuf_iterator<char>());
  std::printf("%s", wheels_summary.c_str());
  EXPECT_NE(wheels_summary.find("forged 0, replayed 0"), std::string::npos) << wheels_summary;
  EXPECT_GT(frames_of("/tmp/nodes.log").size(), 200U);
}

}  // namespace
}  // namespace parallax::testing
