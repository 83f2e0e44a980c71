// Test rig: the two emulated motor controllers on one plant, with the test playing the
// firmware on the same bus (sends WHEEL_CMD / ESTOP, receives and checks the feedback).
// The WHEEL_CMDs are authenticated with a fixed test key that both nodes have (unless
// key_nodes is false).
// Everything is stepped in lockstep at 1 kHz from the test thread: per millisecond the
// firmware sends (every 10 ms), both nodes step, the plant advances, the firmware drains.
#pragma once

#include <unistd.h>

#include <array>
#include <atomic>
#include <memory>
#include <string>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/messages.hpp"
#include "firmware/can/secoc.hpp"
#include "hal/linux/udp_can_bus.hpp"
#include "sim_hal/motor/motor_controller.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"
#include "tests/sim/motor/memory_bus.hpp"

namespace parallax::sim::testing {

enum class Transport { kUdp, kMemory };

inline std::string unique_bus_name() {
  static std::atomic<int> n{0};
  return "mc-" + std::to_string(getpid()) + "-" + std::to_string(n++);
}

class McRig {
 public:
  static constexpr hal::TimeNs kStepNs = hal::kNsPerMs;
  static constexpr hal::TimeNs kCmdPeriodNs = 10 * hal::kNsPerMs;

  explicit McRig(Transport t, PlantOptions plant_options = {}, bool key_nodes = true)
      : plant_(config::kDefaultRobot, plant_options) {
    if (t == Transport::kUdp) {
      const std::string name = unique_bus_name();
      udp_name_ = name;
      for (auto& b : udp_)
        b = std::make_unique<hal::linux_backend::UdpCanBus>(name);
      fw_ = udp_[0].get();
      left_bus_ = udp_[1].get();
      right_bus_ = udp_[2].get();
    } else {
      fw_ = &hub_.add();
      left_bus_ = &hub_.add();
      right_bus_ = &hub_.add();
    }
    left_ = std::make_unique<MotorController>(can::Wheel::kLeft, *left_bus_, plant_);
    right_ = std::make_unique<MotorController>(can::Wheel::kRight, *right_bus_, plant_);
    // The firmware's and both nodes' WHEEL_CMD key (a fixed test key: runs are compared).
    cmd_secoc_.set_key(kTestKey);
    cmd_secoc_.start_trip(1);  // a trip's first frame is a sync, then every 128th
    if (key_nodes) {
      left_->set_key(kTestKey);
      right_->set_key(kTestKey);
    }
  }
  static constexpr can::SecOcKey kTestKey{0x5e, 0xc0, 0xc0, 0x01, 0x02, 0x03, 0x04, 0x05,
                                          0x06, 0x07, 0x08, 0x09, 0x0a, 0x0b, 0x0c, 0x0d};

  [[nodiscard]] bool open() const {
    for (const auto& b : udp_) {
      if (b && !b->is_open()) return false;
    }
    return true;
  }

  // What the firmware sends every 10 ms while `sending`.
  can::WheelCommand command{};
  bool sending = true;

  void tick() {
    if (sending && now_ % kCmdPeriodNs == 0) send_command(command);
    if (now_ % kCmdPeriodNs == 0) ticks_at_feedback_instant_ = plant_.encoder_ticks();
    left_->step(now_);
    right_->step(now_);
    plant_.advance_s(static_cast<double>(kStepNs) * 1e-9);
    now_ += kStepNs;
    drain(0);
  }
  void run_for(hal::TimeNs duration_ns) {
    const hal::TimeNs end = now_ + duration_ns;
    while (now_ < end)
      tick();
  }
  // Collects what may still be in flight (UDP only; the memory bus is synchronous).
  void settle() { drain(udp_[0] ? 20 * hal::kNsPerMs : 0); }

  // The next command, secured; the sync due before it (firmware/can/SECOC.md) goes out first.
  hal::CanFrame protected_command(const can::WheelCommand& c) {
    if (cmd_secoc_.sync_due()) fw_->send(make_sync());
    hal::CanFrame f = can::encode(c);
    cmd_secoc_.protect(f);
    return f;
  }
  void send_command(const can::WheelCommand& c) { send_raw(protected_command(c)); }
  // Both controllers power-cycled: new nodes on the same buses, keyed, keeping only
  // `config`'s secoc_sync_floor (their non-volatile storage).
  void restart_controllers(const MotorControllerConfig& config) {
    left_ = std::make_unique<MotorController>(can::Wheel::kLeft, *left_bus_, plant_, config);
    right_ = std::make_unique<MotorController>(can::Wheel::kRight, *right_bus_, plant_, config);
    left_->set_key(kTestKey);
    right_->set_key(kTestKey);
  }
  // The firmware's freshness moved on by n commands that reached no controller (as if
  // they had been off the bus, or as after n / 100 s of running).
  void advance_sender(int n) {
    for (int i = 0; i < n; ++i) {
      if (cmd_secoc_.sync_due()) (void)make_sync();
      hal::CanFrame f = can::encode(can::WheelCommand{});
      cmd_secoc_.protect(f);
    }
  }
  [[nodiscard]] bool sender_sync_due() const { return cmd_secoc_.sync_due(); }
  hal::CanFrame make_sync() {
    hal::CanFrame sync;
    cmd_secoc_.make_sync(sync);
    return sync;
  }
  hal::CanFrame send_estop(bool latch) {
    can::EStop e;
    e.latch = latch;
    e.reason = can::EStopReason::kOperator;
    hal::CanFrame f = can::encode(e);
    estop_e2e_.protect(f);
    send_raw(f);
    return f;
  }
  // Another node on the same bus (a rogue one in the authentication tests).
  hal::CanBus& extra_node() {
    if (udp_[0]) {
      if (!rogue_udp_) rogue_udp_ = std::make_unique<hal::linux_backend::UdpCanBus>(udp_name_);
      return *rogue_udp_;
    }
    if (rogue_mem_ == nullptr) rogue_mem_ = &hub_.add();
    return *rogue_mem_;
  }
  void send_raw(const hal::CanFrame& f) {
    fw_->send(f);
    last_sent_ = f;
  }
  void drive(double left_rad_s, double right_rad_s) {
    command.left_omega_rad_s = left_rad_s;
    command.right_omega_rad_s = right_rad_s;
    command.enable = true;
  }

  [[nodiscard]] hal::TimeNs now_ns() const { return now_; }
  DiffDrivePlant& plant() { return plant_; }
  MotorController& left() { return *left_; }
  MotorController& right() { return *right_; }
  MotorController& node(can::Wheel w) { return w == can::Wheel::kLeft ? *left_ : *right_; }
  [[nodiscard]] const can::CanInbox<4>& inbox() const { return inbox_; }
  [[nodiscard]] const hal::CanFrame& last_sent() const { return last_sent_; }

  // Firmware-side view of the feedback.
  std::array<can::WheelFeedback, 2> feedback{};
  std::array<can::McHeartbeat, 2> heartbeat{};
  std::array<int, 2> feedback_count{};
  std::array<int, 2> heartbeat_count{};
  std::array<int, 2> feedback_with_e2e_fault{};
  int decode_errors = 0;
  // Plant ticks at the last instant a feedback frame was due (multiple of 10 ms).
  [[nodiscard]] const WheelPair<std::int32_t>& ticks_at_feedback_instant() const {
    return ticks_at_feedback_instant_;
  }

 private:
  void drain(hal::TimeNs timeout_ns) {
    hal::CanFrame f;
    while (fw_->receive(f, timeout_ns) == hal::CanStatus::kOk) {
      const can::RxResult r = inbox_.accept(f, now_);
      if (r.verdict != can::RxVerdict::kAccepted) continue;
      const std::size_t w = r.stream % 2;
      const auto wheel = w == 0 ? can::Wheel::kLeft : can::Wheel::kRight;
      bool ok = false;
      if (r.stream < 2) {
        ok = can::decode(f, wheel, feedback[w]) == can::DecodeStatus::kOk;
        ++feedback_count[w];
        if (feedback[w].faults.e2e_error) ++feedback_with_e2e_fault[w];
      } else {
        ok = can::decode(f, wheel, heartbeat[w]) == can::DecodeStatus::kOk;
        ++heartbeat_count[w];
      }
      if (!ok) ++decode_errors;
    }
  }

  DiffDrivePlant plant_;
  MemoryHub hub_;
  std::array<std::unique_ptr<hal::linux_backend::UdpCanBus>, 3> udp_{};
  std::string udp_name_;
  std::unique_ptr<hal::linux_backend::UdpCanBus> rogue_udp_;
  hal::CanBus* rogue_mem_ = nullptr;
  hal::CanBus* fw_ = nullptr;
  hal::CanBus* left_bus_ = nullptr;
  hal::CanBus* right_bus_ = nullptr;
  std::unique_ptr<MotorController> left_;
  std::unique_ptr<MotorController> right_;
  can::SecOcSender cmd_secoc_;
  can::E2eSender estop_e2e_{can::e2e_data_id(can::ids::kEStop)};
  can::CanInbox<4> inbox_{{can::ids::kWheelFbLeft, can::ids::kWheelFbRight,
                           can::ids::kHeartbeatLeft, can::ids::kHeartbeatRight}};
  hal::TimeNs now_ = 0;
  hal::CanFrame last_sent_{};
  WheelPair<std::int32_t> ticks_at_feedback_instant_{};
};

}  // namespace parallax::sim::testing
