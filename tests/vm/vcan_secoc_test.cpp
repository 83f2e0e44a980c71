// Authenticated wheel commands on a real SocketCAN vcan0 (firmware/can/SECOC.md): both
// emulated motor controllers and their plant, a firmware-side sender and a rogue node, each
// on its own socket. The rogue forges and replays WHEEL_CMDs during the run; no wheel
// speed changes and every attempt is counted.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware/can/secoc.hpp"
#include "firmware/config/robot_params.hpp"
#include "hal/linux/socketcan_bus.hpp"
#include "sim_hal/motor/motor_controller.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"

namespace parallax::testing {
namespace {

namespace can = parallax::can;
using hal::linux_backend::SocketCanBus;

constexpr can::SecOcKey kKey{0x76, 0x63, 0x61, 0x6e, 0x30, 0x2d, 0x6b, 0x65,
                             0x79, 0x2d, 0x74, 0x65, 0x73, 0x74, 0x21, 0x21};

TEST(VcanSecOc, RogueNodeForgesAndReplaysButNoWheelMoves) {
  SocketCanBus fw("vcan0"), rogue("vcan0"), left_bus("vcan0"), right_bus("vcan0");
  ASSERT_TRUE(fw.is_open() && rogue.is_open() && left_bus.is_open() && right_bus.is_open())
      << fw.error();
  sim::DiffDrivePlant plant(config::kDefaultRobot);
  sim::MotorController left(can::Wheel::kLeft, left_bus, plant);
  sim::MotorController right(can::Wheel::kRight, right_bus, plant);
  can::SecOcSender tx;
  can::SecOcSender wrong_key;
  can::SecOcKey other = kKey;
  other[3] ^= 0x10;
  ASSERT_TRUE(left.set_key(kKey) && right.set_key(kKey) && tx.set_key(kKey) &&
              wrong_key.set_key(other));
  ASSERT_TRUE(tx.start_trip(1));  // the controllers take commands after its syncs (SECOC.md)
  std::vector<hal::CanFrame> recorded;
  hal::CanFrame last{};
  int genuine = 0, forged = 0, replayed = 0;
  bool only_genuine_setpoints = true;
  hal::TimeNs t = 0;
  auto step = [&] {
    left.step(t);
    right.step(t);
    plant.advance_s(1e-3);
    t += hal::kNsPerMs;
    for (const double s : {left.setpoint_rad_s(), right.setpoint_rad_s()})
      only_genuine_setpoints = only_genuine_setpoints && (s == 0.0 || s == 2.0 || s == 4.0);
  };
  for (int ms = 0; ms < 1500; ++ms) {
    if (ms % 10 == 0) {
      const double w = ms < 300 ? 2.0 : 4.0;
      if (tx.sync_due()) {
        hal::CanFrame sync;
        ASSERT_TRUE(tx.make_sync(sync));
        ASSERT_EQ(fw.send(sync), hal::CanStatus::kOk);
      }
      last = can::encode(can::WheelCommand{w, w, true});
      tx.protect(last);
      ASSERT_EQ(fw.send(last), hal::CanStatus::kOk);
      ++genuine;
      if (ms < 300) recorded.push_back(last);
    }
    // Forgeries 4/s, below the controllers' attempt limit (10/s, SECOC.md): none is locked
    // out, so every count below is exact. Replays (which do not count towards it) 100/s.
    if (ms >= 500 && ms % 250 == 5) {
      hal::CanFrame f = can::encode(can::WheelCommand{-12.0, 12.0, true});
      wrong_key.protect(f);
      ASSERT_EQ(rogue.send(f), hal::CanStatus::kOk);
      ++forged;
    }
    if (ms >= 500 && ms % 10 == 5) {
      ASSERT_EQ(rogue.send(recorded[static_cast<std::size_t>(ms / 10) % recorded.size()]),
                hal::CanStatus::kOk);
      ASSERT_EQ(rogue.send(last), hal::CanStatus::kOk);
      replayed += 2;
    }
    step();
    usleep(100);  // lets vcan0 deliver before the next step (an emulated CPU is slow)
  }
  for (int i = 0; i < 50; ++i) {  // whatever is still queued
    usleep(1000);
    step();
  }
  EXPECT_TRUE(only_genuine_setpoints);
  EXPECT_NEAR(plant.wheel_omega_rad_s().left, 4.0, 0.3);
  EXPECT_NEAR(plant.wheel_omega_rad_s().right, 4.0, 0.3);
  for (const sim::MotorController* mc : {&left, &right}) {
    const auto& c = mc->counters();
    EXPECT_EQ(c.commands_applied, static_cast<std::uint32_t>(genuine));
    EXPECT_EQ(c.command_spoofed, static_cast<std::uint32_t>(forged));
    EXPECT_EQ(c.command_replayed, static_cast<std::uint32_t>(replayed));
    EXPECT_EQ(c.command_rejected, static_cast<std::uint32_t>(forged + replayed));
  }
  std::printf("vcan0: %d genuine commands applied, %d forged and %d replayed refused per node\n",
              genuine, forged, replayed);
}

}  // namespace
}  // namespace parallax::testing
