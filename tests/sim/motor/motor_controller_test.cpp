// The emulated motor controllers over a real user-space CAN bus (udp:NAME, unique per
// test) and over the in-memory bus, stepped in lockstep from the test: speed control,
// feedback and heartbeat on the wire, command timeout, E2E rejection, ESTOP latch, stall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "firmware/core/heap_monitor.hpp"
#include "tests/sim/motor/mc_rig.hpp"

namespace parallax::sim::testing {
namespace {

constexpr hal::TimeNs kMs = hal::kNsPerMs;

class MotorControllerTest : public ::testing::TestWithParam<Transport> {
 protected:
  void SetUp() override { ASSERT_TRUE(rig.open()) << "could not open the UDP bus"; }
  McRig rig{GetParam()};
};

TEST_P(MotorControllerTest, CommandDrivesWheelsToSetSpeed) {
  rig.drive(8.0, 5.0);
  rig.run_for(1000 * kMs);
  // Average over the last 0.5 s: the encoder quantisation makes the loop dither a little.
  double sum_l = 0.0;
  double sum_r = 0.0;
  double worst = 0.0;
  for (int i = 0; i < 500; ++i) {
    rig.tick();
    const auto w = rig.plant().wheel_omega_rad_s();
    sum_l += w.left;
    sum_r += w.right;
    worst = std::max({worst, std::abs(w.left - 8.0), std::abs(w.right - 5.0)});
  }
  EXPECT_NEAR(sum_l / 500.0, 8.0, 0.02);
  EXPECT_NEAR(sum_r / 500.0, 5.0, 0.02);
  EXPECT_LT(worst, 0.2);
  EXPECT_EQ(rig.left().state(), can::McState::kOperational);
  EXPECT_FALSE(rig.left().faults().any());
  EXPECT_FALSE(rig.right().faults().any());
  rig.settle();
  EXPECT_NEAR(rig.feedback[0].omega_rad_s, 8.0, 0.3);
  EXPECT_NEAR(rig.feedback[1].omega_rad_s, 5.0, 0.3);
  // Left wheel faster than the right: the robot turned clockwise (negative yaw).
  EXPECT_LT(rig.plant().pose().yaw_rad, 0.0);
}

TEST_P(MotorControllerTest, SpeedStepSettlesWithLittleOvershoot) {
  rig.drive(10.0, 10.0);
  double peak = 0.0;
  hal::TimeNs t90 = -1;
  for (int i = 0; i < 600; ++i) {
    rig.tick();
    const double w = rig.plant().wheel_omega_rad_s().left;
    peak = std::max(peak, w);
    if (t90 < 0 && w >= 9.0) t90 = rig.now_ns();
  }
  // Designed closed loop: first order, 30 ms (90 % in ~70 ms plus the estimator's lag).
  EXPECT_GT(t90, 0);
  EXPECT_LT(t90, 150 * kMs);
  EXPECT_LT(peak, 10.0 * 1.1);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 10.0, 0.2);
}

TEST_P(MotorControllerTest, FeedbackAndHeartbeatDecodeAndPassE2e) {
  rig.drive(6.0, -4.0);
  rig.run_for(2000 * kMs);  // instants 0, 10, ..., 1990 ms
  rig.settle();
  EXPECT_EQ(rig.feedback_count[0], 200);
  EXPECT_EQ(rig.feedback_count[1], 200);
  EXPECT_EQ(rig.heartbeat_count[0], 20);
  EXPECT_EQ(rig.heartbeat_count[1], 20);
  const auto& c = rig.inbox().counters();
  EXPECT_EQ(c.e2e_rejected, 0U);
  EXPECT_EQ(c.wrong_length, 0U);
  EXPECT_EQ(rig.decode_errors, 0);
  EXPECT_EQ(c.accepted, 440U);
  // The last feedback carries the encoder count of its instant (1990 ms).
  EXPECT_EQ(rig.feedback[0].encoder_ticks, rig.ticks_at_feedback_instant().left);
  EXPECT_EQ(rig.feedback[1].encoder_ticks, rig.ticks_at_feedback_instant().right);
  EXPECT_GT(rig.feedback[0].encoder_ticks, 0);
  EXPECT_LT(rig.feedback[1].encoder_ticks, 0);
  EXPECT_FALSE(rig.feedback[0].faults.any());
  EXPECT_EQ(rig.heartbeat[0].state, can::McState::kOperational);
  EXPECT_EQ(rig.heartbeat[1].uptime_s, 1);  // last heartbeat at 1.9 s
  EXPECT_EQ(rig.heartbeat[0].e2e_errors, 0);
  EXPECT_EQ(rig.left().counters().commands_applied, 200U);
  EXPECT_EQ(rig.left().counters().tx_failed, 0U);
}

TEST_P(MotorControllerTest, NoCommandFor200msBrakesToZeroWithTimeoutFault) {
  rig.drive(10.0, 10.0);
  rig.run_for(500 * kMs);  // last command at 490 ms
  rig.sending = false;
  rig.run_for(190 * kMs);  // t = 690 ms: exactly 200 ms since the last command
  EXPECT_FALSE(rig.left().command_timed_out());
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 10.0, 0.3);
  rig.run_for(10 * kMs);
  EXPECT_TRUE(rig.left().command_timed_out());
  EXPECT_TRUE(rig.right().command_timed_out());
  rig.run_for(1000 * kMs);
  rig.settle();
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 0.0, 0.05);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().right, 0.0, 0.05);
  EXPECT_TRUE(rig.feedback[0].faults.command_timeout);
  EXPECT_TRUE(rig.feedback[1].faults.command_timeout);
  EXPECT_NEAR(rig.feedback[0].omega_rad_s, 0.0, 0.2);
  EXPECT_EQ(rig.heartbeat[0].state, can::McState::kBraking);
  EXPECT_EQ(rig.heartbeat[1].state, can::McState::kBraking);
  EXPECT_EQ(rig.heartbeat[0].command_timeouts, 1);
  // Commands again: the node recovers (its E2E receiver restarts the sequence).
  rig.sending = true;
  rig.run_for(500 * kMs);
  rig.settle();
  EXPECT_FALSE(rig.feedback[0].faults.command_timeout);
  EXPECT_EQ(rig.heartbeat[0].state, can::McState::kOperational);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 10.0, 0.3);
  EXPECT_EQ(rig.left().e2e_errors(), 0U);
}

TEST_P(MotorControllerTest, NodeThatNeverHearsACommandStaysBraked) {
  rig.sending = false;
  rig.run_for(300 * kMs);
  rig.settle();
  EXPECT_EQ(rig.heartbeat[0].state, can::McState::kBoot);
  EXPECT_TRUE(rig.feedback[0].faults.command_timeout);
  EXPECT_EQ(rig.heartbeat[0].command_timeouts, 0);  // boot is not a lost command stream
  EXPECT_EQ(rig.plant().wheel_omega_rad_s().left, 0.0);
}

TEST_P(MotorControllerTest, CorruptedCommandIsRejectedCountedAndReported) {
  rig.drive(5.0, 5.0);
  rig.run_for(500 * kMs);
  rig.sending = false;
  // A command for 15 rad/s with one payload bit flipped after protection: CRC mismatch.
  can::WheelCommand fast{15.0, 15.0, true};
  hal::CanFrame bad = rig.protected_command(fast);
  bad.data[3] ^= 0x10;
  rig.send_raw(bad);
  rig.run_for(10 * kMs);
  rig.sending = true;
  rig.run_for(300 * kMs);
  rig.settle();
  EXPECT_EQ(rig.left().e2e_errors(), 1U);
  EXPECT_EQ(rig.right().e2e_errors(), 1U);
  EXPECT_EQ(rig.left().counters().command_rejected, 1U);
  EXPECT_EQ(rig.left().setpoint_rad_s(), 5.0);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 5.0, 0.2);
  // FaultE2E went out in exactly one feedback frame, then cleared with the next good one.
  EXPECT_EQ(rig.feedback_with_e2e_fault[0], 1);
  EXPECT_EQ(rig.feedback_with_e2e_fault[1], 1);
  EXPECT_FALSE(rig.feedback[0].faults.e2e_error);
  EXPECT_EQ(rig.heartbeat[0].e2e_errors, 1);
  EXPECT_EQ(rig.heartbeat[1].e2e_errors, 1);
}

TEST_P(MotorControllerTest, ReplayedCommandIsRejected) {
  rig.drive(2.0, 2.0);
  rig.run_for(200 * kMs);
  const hal::CanFrame old = rig.last_sent();  // a genuine 2 rad/s command
  rig.drive(6.0, 6.0);
  rig.run_for(300 * kMs);
  // The same frame again right after it was sent (same counter): kRepeated.
  rig.send_raw(rig.last_sent());
  rig.run_for(1 * kMs);
  EXPECT_EQ(rig.left().e2e_errors(), 1U);
  EXPECT_TRUE(rig.left().faults().e2e_error);
  // An old frame replayed: its counter is out of sequence, and its 2 rad/s is not applied.
  rig.send_raw(old);
  rig.run_for(300 * kMs);
  rig.settle();
  EXPECT_GE(rig.left().e2e_errors(), 2U);
  EXPECT_EQ(rig.left().setpoint_rad_s(), 6.0);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 6.0, 0.2);
  EXPECT_GE(rig.feedback_with_e2e_fault[0], 1);
  EXPECT_FALSE(rig.left().command_timed_out());  // the resync took two frames, not 200 ms
  EXPECT_EQ(rig.heartbeat[0].e2e_errors, rig.left().e2e_errors());
}

TEST_P(MotorControllerTest, EStopLatchesUntilReleased) {
  rig.drive(8.0, 8.0);
  rig.run_for(500 * kMs);
  rig.send_estop(true);
  rig.run_for(1000 * kMs);  // commands keep coming; the latch wins
  rig.settle();
  EXPECT_TRUE(rig.left().estop_latched());
  EXPECT_TRUE(rig.right().estop_latched());
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 0.0, 0.05);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().right, 0.0, 0.05);
  EXPECT_EQ(rig.heartbeat[0].state, can::McState::kBraking);
  EXPECT_FALSE(rig.feedback[0].faults.command_timeout);
  rig.send_estop(false);
  rig.run_for(500 * kMs);
  rig.settle();
  EXPECT_FALSE(rig.left().estop_latched());
  EXPECT_EQ(rig.heartbeat[0].state, can::McState::kOperational);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 8.0, 0.2);
  EXPECT_EQ(rig.left().counters().estops_engaged, 1U);
  EXPECT_EQ(rig.left().e2e_errors(), 0U);
}

TEST_P(MotorControllerTest, EStopEngagesFailSafeButReleasesOnlyWhenE2eAccepts) {
  rig.drive(8.0, 8.0);
  rig.run_for(100 * kMs);
  const hal::CanFrame engage = rig.send_estop(true);
  rig.run_for(10 * kMs);
  const hal::CanFrame release = rig.send_estop(false);
  rig.run_for(10 * kMs);
  ASSERT_FALSE(rig.left().estop_latched());
  // The old engage frame again: out of sequence (rejected, counted), but its CRC is right
  // and stopping is the safe side, so it engages.
  rig.send_raw(engage);
  rig.run_for(10 * kMs);
  EXPECT_TRUE(rig.left().estop_latched());
  EXPECT_EQ(rig.left().e2e_errors(), 1U);
  // The old release frame again: rejected (the stream is resynchronising): stays latched.
  rig.send_raw(release);
  rig.run_for(10 * kMs);
  EXPECT_TRUE(rig.left().estop_latched());
  EXPECT_EQ(rig.left().e2e_errors(), 2U);
  // A corrupted release is rejected too.
  can::EStop e;
  hal::CanFrame bad = can::encode(e);
  bad.data[0] = 0x55;
  rig.send_raw(bad);
  rig.run_for(10 * kMs);
  EXPECT_TRUE(rig.left().estop_latched());
  EXPECT_EQ(rig.left().e2e_errors(), 3U);
  // A fresh release, next in sequence after the replayed one, completes the resync.
  rig.send_estop(false);
  rig.run_for(10 * kMs);
  EXPECT_FALSE(rig.left().estop_latched());
  EXPECT_FALSE(rig.right().estop_latched());
}

TEST_P(MotorControllerTest, BlockedWheelReportsStallAndRecoversWithoutWindup) {
  rig.drive(10.0, 10.0);
  rig.plant().set_blocked(true);
  rig.run_for(500 * kMs);
  rig.settle();
  EXPECT_TRUE(rig.feedback[0].faults.stall);
  EXPECT_EQ(rig.heartbeat[0].state, can::McState::kFault);
  EXPECT_TRUE(rig.plant().motor().left.current_limited);
  rig.plant().set_blocked(false);
  double peak = 0.0;
  for (int i = 0; i < 800; ++i) {
    rig.tick();
    peak = std::max(peak, rig.plant().wheel_omega_rad_s().left);
  }
  EXPECT_LT(peak, 10.0 * 1.1);  // the integral did not wind up while stalled
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, 10.0, 0.2);
  EXPECT_FALSE(rig.left().faults().stall);
}

TEST_P(MotorControllerTest, SetpointIsClampedToTheMotorLimit) {
  rig.drive(28.0, -28.0);  // inside the DBC range, beyond limits.max_wheel_rad_s
  rig.run_for(800 * kMs);
  const double limit = config::kDefaultRobot.limits.max_wheel_rad_s;
  EXPECT_EQ(rig.left().setpoint_rad_s(), limit);
  EXPECT_EQ(rig.right().setpoint_rad_s(), -limit);
  EXPECT_NEAR(rig.plant().wheel_omega_rad_s().left, limit, 0.3);
}

std::string transport_name(const ::testing::TestParamInfo<Transport>& p) {
  return p.param == Transport::kUdp ? "Udp" : "Memory";
}

INSTANTIATE_TEST_SUITE_P(Bus, MotorControllerTest,
                         ::testing::Values(Transport::kUdp, Transport::kMemory), transport_name);

// The nodes, the UDP bus and the plant together run without touching the heap.
TEST(MotorControllerLockstep, SteppingDoesNotAllocate) {
  ASSERT_TRUE(core::heap_monitor_active());
  McRig rig(Transport::kUdp);
  ASSERT_TRUE(rig.open());
  rig.drive(5.0, -5.0);
  rig.run_for(50 * kMs);
  core::HeapRegion region;
  rig.run_for(500 * kMs);
  rig.send_estop(true);
  rig.run_for(300 * kMs);
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_GT(rig.left().counters().feedback_sent, 80U);
}

// Same frames in, same plant out, bit for bit: the nodes have no hidden time source.
TEST(MotorControllerLockstep, RunsAreDeterministic) {
  auto run = [] {
    McRig rig(Transport::kMemory, PlantOptions{.encoder_noise_ticks = 0.7, .seed = 3});
    rig.drive(7.0, 3.0);
    rig.run_for(700 * kMs);
    rig.send_estop(true);
    rig.run_for(300 * kMs);
    return rig.plant().state();
  };
  const auto a = run();
  EXPECT_EQ(a, run());
}

}  // namespace
}  // namespace parallax::sim::testing
