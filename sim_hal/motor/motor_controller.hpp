// An emulated motor-controller node (MCL or MCR of the DBC) on any hal::CanBus: the
// stand-in for the robot's two motor drivers. One instance per wheel; both drive the same
// DiffDrivePlant, each its own motor.
//
//   receives  WHEEL_CMD (its wheel's setpoint), authenticated (firmware/can/SECOC.md: MAC
//             and freshness; a forged or replayed command is counted and ignored; none is
//             accepted before an authentic SECOC_SYNC), SECOC_SYNC, and
//             ESTOP, E2E-checked via CanInbox. Without a key (set_key) it refuses every
//             command and stays braked.
//   runs      a velocity PI on the encoder-measured speed, output = plant motor voltage
//   sends     WHEEL_FB_L/R every 10 ms, MC_HEARTBEAT_L/R every 100 ms (periods from the DBC)
//   brakes    (setpoint 0) when no valid command came for command_timeout_ns, while an
//             ESTOP is latched, and before the first command (state BOOT)
//
// Lockstep: no threads, no sleeping. The simulator calls step(now_ns) with its own time
// (1 kHz, the plant's rate, is the intended cadence; the loop runs once per call), so a
// run is deterministic given the frames that arrive. The bus is drained with zero-timeout
// receives; frames can also be handed in directly with handle_frame().
//
// ESTOP engages fail-safe: an ESTOP with latch=1 whose CRC is right engages even when its
// E2E sequence is not (repeated or out-of-order counter); releasing needs a fully accepted
// frame with latch=0.
#pragma once

#include <cstdint>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/messages.hpp"
#include "firmware/can/secoc.hpp"
#include "hal/can_bus.hpp"
#include "sim_hal/motor/motor_controller_config.hpp"
#include "sim_hal/motor/pi_controller.hpp"
#include "sim_hal/motor/speed_estimator.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"

namespace parallax::sim {

struct MotorControllerCounters {
  std::uint32_t commands_applied = 0;    // WHEEL_CMD accepted and decoded
  std::uint32_t command_rejected = 0;    // WHEEL_CMD failed authentication, length or DBC range
  std::uint32_t command_spoofed = 0;     // ... of which: MAC wrong (forged, wrong key, corrupted)
  std::uint32_t command_replayed = 0;    // ... of which: MAC right for an old freshness value
  std::uint32_t command_unkeyed = 0;     // ... of which: refused because this node has no key
  std::uint32_t command_locked_out = 0;  // ... of which: refused unchecked (too many bad MACs)
  std::uint32_t command_not_synced = 0;  // refused before the first sync (not in rejected)
  std::uint32_t syncs_accepted = 0;      // SECOC_SYNC taken
  std::uint32_t syncs_rejected = 0;      // SECOC_SYNC forged, replayed or locked out
  std::uint32_t feedback_sent = 0;
  std::uint32_t heartbeats_sent = 0;
  std::uint32_t tx_failed = 0;  // bus.send() did not return kOk
  std::uint32_t estops_engaged = 0;
};

class MotorController {
 public:
  static constexpr int kMaxFramesPerStep = 64;  // bounds the drain of one step()

  MotorController(can::Wheel wheel, hal::CanBus& bus, DiffDrivePlant& plant,
                  const MotorControllerConfig& config);
  // Defaults from the plant's parameters (motor_controller_config).
  MotorController(can::Wheel wheel, hal::CanBus& bus, DiffDrivePlant& plant);

  // Init: the WHEEL_CMD authentication key (allocates in mbed TLS). False if refused.
  bool set_key(const can::SecOcKey& key) { return secoc_.set_key(key); }
  [[nodiscard]] bool keyed() const { return secoc_.keyed(); }

  // Receive what is on the bus, run the speed loop, set the motor voltage, send feedback
  // and heartbeat when due. now_ns must not decrease; the first call is the node's boot.
  void step(hal::TimeNs now_ns);
  // Processes one received frame (step() calls it for every frame it drains).
  void handle_frame(const hal::CanFrame& frame, hal::TimeNs now_ns);

  [[nodiscard]] can::McState state() const;
  [[nodiscard]] can::WheelFaults faults() const;
  [[nodiscard]] bool command_timed_out() const { return timed_out_; }
  [[nodiscard]] bool estop_latched() const { return estop_; }
  [[nodiscard]] double setpoint_rad_s() const { return setpoint_rad_s_; }
  [[nodiscard]] double target_rad_s() const { return target_rad_s_; }  // after braking
  [[nodiscard]] double measured_omega_rad_s() const { return speed_.omega_rad_s(); }
  [[nodiscard]] double voltage_v() const { return voltage_v_; }
  [[nodiscard]] std::uint16_t command_timeouts() const { return command_timeouts_; }
  // E2E rejections (ESTOP) plus refused commands (authentication), as the heartbeat reports.
  [[nodiscard]] std::uint32_t e2e_errors() const {
    return inbox_.counters().e2e_rejected + secoc_.counters().rejected();
  }
  [[nodiscard]] const can::InboxCounters& inbox_counters() const { return inbox_.counters(); }
  [[nodiscard]] const MotorControllerCounters& counters() const { return counters_; }
  [[nodiscard]] const can::SecOcCounters& secoc_counters() const { return secoc_.counters(); }
  // The last accepted sync's freshness value (0: none): what the node would keep in its
  // non-volatile storage (+1 is the next start's secoc_sync_floor).
  [[nodiscard]] std::uint64_t secoc_last_sync() const { return secoc_.last_sync_freshness(); }
  [[nodiscard]] const MotorControllerConfig& config() const { return config_; }
  [[nodiscard]] can::Wheel wheel() const { return wheel_; }

 private:
  static constexpr std::size_t kCmdStream = 0;
  static constexpr std::size_t kEStopStream = 1;
  static constexpr std::size_t kSyncStream = 2;

  void boot(hal::TimeNs now_ns);
  void on_command(const hal::CanFrame& frame, hal::TimeNs now_ns);
  void on_sync(const hal::CanFrame& frame, hal::TimeNs now_ns);
  void note_refused();
  void on_estop(const hal::CanFrame& frame, bool fully_accepted);
  void update_timeout(hal::TimeNs now_ns);
  void control(hal::TimeNs now_ns);
  void send_feedback();
  void send_heartbeat(hal::TimeNs now_ns);
  void send(hal::CanFrame& frame, can::E2eSender& e2e);

  can::Wheel wheel_;
  Side side_;
  hal::CanBus& bus_;
  DiffDrivePlant& plant_;
  MotorControllerConfig config_;
  can::CanInbox<3> inbox_;
  can::SecOcReceiver secoc_;
  can::E2eSender feedback_e2e_;
  can::E2eSender heartbeat_e2e_;
  PiController pi_;
  EncoderSpeedEstimator speed_;

  bool booted_ = false;
  hal::TimeNs boot_ns_ = 0;
  hal::TimeNs last_control_ns_ = 0;
  hal::TimeNs last_valid_command_ns_ = 0;
  hal::TimeNs next_feedback_ns_ = 0;
  hal::TimeNs next_heartbeat_ns_ = 0;
  bool any_command_ = false;
  bool enabled_ = false;
  bool timed_out_ = false;
  bool estop_ = false;
  // FaultE2E stays up until it has gone out in at least one feedback frame, so a single
  // rejected command between two good ones is still reported.
  bool e2e_fault_ = false;
  bool e2e_fault_reported_ = false;
  hal::TimeNs stall_ns_ = 0;
  bool stall_ = false;
  double setpoint_rad_s_ = 0.0;
  double target_rad_s_ = 0.0;
  double voltage_v_ = 0.0;
  std::uint16_t command_timeouts_ = 0;
  MotorControllerCounters counters_{};
};

}  // namespace parallax::sim
