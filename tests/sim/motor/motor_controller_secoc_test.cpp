// Authenticated wheel commands at the emulated motor controllers (firmware/can/SECOC.md):
// a rogue node on the same bus (the user-space UDP bus, and the in-memory bus) forges and
// replays WHEEL_CMDs during a run; no wheel speed changes and every attempt is counted.
#include <gtest/gtest.h>

#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "firmware/can/secoc.hpp"
#include "sim_hal/motor/secoc_state.hpp"
#include "tests/sim/motor/mc_rig.hpp"

namespace parallax::sim::testing {
namespace {

constexpr hal::TimeNs kMs = hal::kNsPerMs;

struct RunResult {
  DiffDrivePlant::State plant = DiffDrivePlant::State::Zero();
  std::vector<double> setpoints;  // left, right per tick after the first command
  MotorControllerCounters left{}, right{};
};

// 0.3 s at (2, 2) rad/s, then 2 s at (4, -3); with `rogue`, from 0.5 s on, every
// `rogue_period_ms` (5 ms after the genuine command) the rogue sends: a command made with a
// wrong key, one with the MAC guessed as zero, a replay of a recorded (2, 2) command and a
// replay of the latest genuine command.
RunResult run(Transport t, bool rogue, int* attempts = nullptr, int rogue_period_ms = 250) {
  McRig rig(t);
  EXPECT_TRUE(rig.open());
  RunResult r;
  std::vector<hal::CanFrame> recorded;
  can::SecOcSender wrong_key(1000);
  can::SecOcKey other = McRig::kTestKey;
  other[0] ^= 0x80;
  wrong_key.set_key(other);
  int sent = 0;
  rig.drive(2.0, 2.0);
  for (int ms = 0; ms < 2300; ++ms) {
    if (ms == 300) rig.drive(4.0, -3.0);
    if (ms < 300 && ms % 10 == 1) recorded.push_back(rig.last_sent());
    if (rogue && ms >= 500 && ms % rogue_period_ms == 5) {
      hal::CanBus& bus = rig.extra_node();
      hal::CanFrame forged = can::encode(can::WheelCommand{15.0, 15.0, true});
      wrong_key.protect(forged);
      bus.send(forged);
      hal::CanFrame zero = can::encode(can::WheelCommand{-15.0, 15.0, true});
      zero.data[4] = static_cast<std::uint8_t>(zero.data[4] | (rig.last_sent().data[4] & 0xFE));
      bus.send(zero);
      bus.send(recorded[static_cast<std::size_t>(ms) % recorded.size()]);
      bus.send(rig.last_sent());
      sent += 4;
    }
    rig.tick();
    if (ms >= 1) {
      r.setpoints.push_back(rig.left().setpoint_rad_s());
      r.setpoints.push_back(rig.right().setpoint_rad_s());
    }
  }
  rig.settle();
  r.plant = rig.plant().state();
  r.left = rig.left().counters();
  r.right = rig.right().counters();
  if (attempts != nullptr) *attempts = sent;
  return r;
}

class RogueNode : public ::testing::TestWithParam<Transport> {};

// Below the attempt limit (8 bad MACs/s against a leak of 10/s, SECOC.md): nothing is
// locked out, and no forged or replayed command changes anything.
TEST_P(RogueNode, ForgedAndReplayedCommandsChangeNoWheelAndAreCounted) {
  int attempts = 0;
  const RunResult clean = run(GetParam(), false);
  const RunResult attacked = run(GetParam(), true, &attempts);
  ASSERT_EQ(attempts, 8 * 4);
  // Every setpoint, tick by tick, is the genuine one.
  EXPECT_EQ(attacked.setpoints, clean.setpoints);
  EXPECT_EQ(attacked.left.commands_applied, clean.left.commands_applied);
  EXPECT_EQ(attacked.left.commands_applied, 230U);
  for (const MotorControllerCounters& c : {attacked.left, attacked.right}) {
    EXPECT_EQ(c.command_rejected, static_cast<std::uint32_t>(attempts));
    EXPECT_EQ(c.command_spoofed, static_cast<std::uint32_t>(attempts / 2));
    EXPECT_EQ(c.command_replayed, static_cast<std::uint32_t>(attempts / 2));
  }
  EXPECT_EQ(clean.left.command_rejected, 0U);
  // The in-memory bus is synchronous: then even the plant is the same, bit for bit.
  if (GetParam() == Transport::kMemory) {
    EXPECT_EQ(attacked.plant, clean.plant);
  }
}

// A flood (200 bad MACs/s): after 17 the controller locks out (SECOC.md, attempt limiting)
// and refuses everything for 1 s at a time, the genuine commands too; no forged command is
// ever applied, far fewer MACs are checked than frames arrive, and the refusals are counted
// for the heartbeat (what the firmware's supervisor stops on).
TEST_P(RogueNode, AFloodLocksTheControllerOutAndNoForgedCommandIsApplied) {
  int attempts = 0;
  const RunResult attacked = run(GetParam(), true, &attempts, 10);
  ASSERT_EQ(attempts, 180 * 4);
  for (const double sp : attacked.setpoints) {
    EXPECT_NE(sp, 15.0);
    EXPECT_NE(sp, -15.0);
  }
  for (const MotorControllerCounters& c : {attacked.left, attacked.right}) {
    EXPECT_GT(c.command_locked_out, 0U);
    // 1.8 s of flood: 17 checks to fill the bucket, then ~11 per lockout cycle.
    EXPECT_LE(c.command_spoofed, 17U + 11U * 2U);
    EXPECT_LT(c.commands_applied, 230U);  // genuine commands refused while locked out
  }
}

std::string transport_name(const ::testing::TestParamInfo<Transport>& p) {
  return p.param == Transport::kUdp ? "Udp" : "Memory";
}
INSTANTIATE_TEST_SUITE_P(Bus, RogueNode, ::testing::Values(Transport::kUdp, Transport::kMemory),
                         transport_name);

// A command timeout brakes the wheels but does not reset the freshness: a frame recorded
// before the silence is still a replay after it, and the sender's next genuine command is
// accepted (its freshness went on counting).
TEST(MotorControllerSecOc, FreshnessSurvivesACommandTimeout) {
  McRig rig(Transport::kMemory);
  rig.drive(2.0, 2.0);
  rig.run_for(100 * kMs);
  const hal::CanFrame recorded = rig.last_sent();
  rig.run_for(200 * kMs);
  rig.sending = false;
  rig.run_for(500 * kMs);  // longer than command_timeout_ns (200 ms)
  ASSERT_GE(rig.left().command_timeouts(), 1U);
  ASSERT_TRUE(rig.left().command_timed_out());  // braking
  const MotorControllerCounters before = rig.left().counters();
  rig.extra_node().send(recorded);
  rig.run_for(10 * kMs);
  EXPECT_EQ(rig.left().counters().command_replayed, before.command_replayed + 1U);
  EXPECT_EQ(rig.left().counters().commands_applied, before.commands_applied);
  EXPECT_TRUE(rig.left().command_timed_out());  // the replay did not release the brake
  rig.drive(4.0, -3.0);
  rig.sending = true;
  rig.run_for(50 * kMs);
  EXPECT_GT(rig.left().counters().commands_applied, before.commands_applied);
  EXPECT_FALSE(rig.left().command_timed_out());
  EXPECT_EQ(rig.left().setpoint_rad_s(), 4.0);
}

// A node without a key (its key file was refused) applies no command: the wheels stay
// braked and every command is counted as refused.
TEST(MotorControllerSecOc, NodeWithoutKeyRefusesAllCommandsAndStaysBraked) {
  McRig rig(Transport::kMemory, {}, false);
  rig.drive(6.0, 6.0);
  rig.run_for(500 * kMs);
  rig.settle();
  EXPECT_FALSE(rig.left().keyed());
  EXPECT_EQ(rig.left().counters().commands_applied, 0U);
  EXPECT_EQ(rig.left().counters().command_unkeyed, 50U);
  EXPECT_EQ(rig.right().counters().command_unkeyed, 50U);
  EXPECT_EQ(rig.left().state(), can::McState::kBoot);
  EXPECT_EQ(rig.plant().wheel_omega_rad_s().left, 0.0);
  EXPECT_EQ(rig.plant().wheel_omega_rad_s().right, 0.0);
  EXPECT_TRUE(rig.feedback[0].faults.e2e_error);
}

// Controllers restarted while the firmware runs on (firmware/can/SECOC.md, "Trips and
// synchronisation"): after 3 s, and with the firmware's freshness 600 s on (60 000 values,
// beyond the old boot window of 16 384), the new nodes brake until the firmware's next
// SECOC_SYNC (at most 128 values = 1.27 s away) and then apply every command; nothing is
// reported as refused. Before the fix the 600 s case refused every command (bad_mac).
TEST(MotorControllerSecOc, ControllersRestartedAt3sAnd600sFollowWithinOneSyncPeriod) {
  for (const int skipped : {0, 60000 - 300}) {
    SCOPED_TRACE(skipped);
    McRig rig(Transport::kMemory);
    rig.drive(2.0, 2.0);
    rig.run_for(3000 * kMs);
    ASSERT_EQ(rig.left().counters().commands_applied, 300U);
    rig.advance_sender(skipped);
    const std::uint64_t kept = rig.left().secoc_last_sync();
    EXPECT_GT(kept, 0U);
    MotorControllerConfig cfg = rig.left().config();
    cfg.secoc_sync_floor = kept + 1;
    rig.restart_controllers(cfg);
    rig.run_for(2000 * kMs);
    for (const MotorController* mc : {&rig.left(), &rig.right()}) {
      const MotorControllerCounters& c = mc->counters();
      EXPECT_LE(c.command_not_synced, 127U);
      EXPECT_EQ(c.commands_applied + c.command_not_synced, 200U);
      EXPECT_EQ(c.command_rejected, 0U);
      EXPECT_EQ(c.syncs_accepted, 1U + (c.command_not_synced < 73U ? 1U : 0U));
      EXPECT_EQ(mc->e2e_errors(), 0U);
      EXPECT_FALSE(mc->command_timed_out());
    }
    EXPECT_NEAR(rig.left().setpoint_rad_s(), 2.0, 1e-9);
  }
}

// A session recorded before the controllers' restart, replayed to them afterwards in order
// (its syncs first): with the last sync kept as the floor, nothing of it is accepted and the
// wheels stay braked; the genuine sender is followed once it syncs.
TEST(MotorControllerSecOc, ARecordedSessionReplayedAfterARestartMovesNoWheel) {
  McRig rig(Transport::kMemory);
  std::vector<hal::CanFrame> recorded;
  rig.drive(3.0, 3.0);
  rig.sending = false;
  for (int i = 0; i < 300; ++i) {  // 3 s of the firmware's traffic, sync frames included
    if (rig.sender_sync_due()) {
      recorded.push_back(rig.make_sync());
      rig.send_raw(recorded.back());
    }
    const hal::CanFrame f = rig.protected_command(rig.command);
    rig.send_raw(f);
    recorded.push_back(f);
    rig.run_for(10 * kMs);
  }
  ASSERT_EQ(rig.left().counters().commands_applied, 300U);
  MotorControllerConfig cfg = rig.left().config();
  cfg.secoc_sync_floor = rig.left().secoc_last_sync() + 1;
  rig.restart_controllers(cfg);
  for (const hal::CanFrame& f : recorded) {
    rig.extra_node().send(f);
    rig.run_for(10 * kMs);
  }
  for (const MotorController* mc : {&rig.left(), &rig.right()}) {
    EXPECT_EQ(mc->counters().commands_applied, 0U);
    EXPECT_EQ(mc->counters().syncs_accepted, 0U);
    EXPECT_EQ(mc->counters().syncs_rejected, 3U);  // the recording's syncs: replays
    EXPECT_EQ(mc->target_rad_s(), 0.0);
  }
  rig.sending = true;
  rig.run_for(2000 * kMs);
  EXPECT_GT(rig.left().counters().commands_applied, 0U);
  EXPECT_NEAR(rig.left().setpoint_rad_s(), 3.0, 1e-9);
}

// The state parallax-sim keeps for its controllers (--secoc-state): written 0600, read
// back equal; a missing file is nothing kept; a file others may read is refused.
TEST(MotorControllerSecOc, TheKeptSyncStateRoundTripsAndUnsafeFilesAreRefused) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("parallax-secoc-state-" + std::to_string(getpid())))
                              .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/mc-secoc.state";
  SecOcState s{};
  std::string err;
  ASSERT_TRUE(load_secoc_state(path, s, err)) << err;
  EXPECT_EQ(s, (SecOcState{0, 0}));
  ASSERT_TRUE(store_secoc_state(path, {can::secoc_trip_start(3) + 128, 7}, err)) << err;
  ASSERT_TRUE(load_secoc_state(path, s, err)) << err;
  EXPECT_EQ(s, (SecOcState{can::secoc_trip_start(3) + 128, 7}));
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  ::chmod(path.c_str(), 0644);
  EXPECT_FALSE(load_secoc_state(path, s, err));
  std::ofstream(dir + "/bad") << "left right\n";
  ::chmod((dir + "/bad").c_str(), 0600);
  EXPECT_FALSE(load_secoc_state(dir + "/bad", s, err));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace parallax::sim::testing
