#include "sim_hal/motor/motor_controller.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::sim {

namespace {

Side side_of(can::Wheel w) {
  return w == can::Wheel::kLeft ? Side::kLeft : Side::kRight;
}

std::uint16_t saturate_u16(std::int64_t v) {
  return static_cast<std::uint16_t>(std::clamp<std::int64_t>(v, 0, 65535));
}

// An E2E rejection that still proves the frame intact (right CRC, right length): only its
// place in the sequence is wrong.
bool crc_intact(can::E2eStatus s) {
  return s == can::E2eStatus::kRepeated || s == can::E2eStatus::kWrongSequence ||
         s == can::E2eStatus::kSyncing;
}

}  // namespace

MotorController::MotorController(can::Wheel wheel, hal::CanBus& bus, DiffDrivePlant& plant,
                                 const MotorControllerConfig& config)
    : wheel_(wheel),
      side_(side_of(wheel)),
      bus_(bus),
      plant_(plant),
      config_(config),
      inbox_({can::ids::kWheelCmd, can::ids::kEStop, can::ids::kSecOcSync}),
      secoc_(can::ids::kWheelCmd,
             [&config] {
               can::SecOcReceiverConfig c;
               c.require_sync = config.secoc_require_sync;
               c.sync_floor = config.secoc_sync_floor;
               return c;
             }()),
      feedback_e2e_(can::e2e_data_id(can::feedback_id(wheel))),
      heartbeat_e2e_(can::e2e_data_id(can::heartbeat_id(wheel))),
      pi_(config.gains),
      speed_(config.encoder_ticks_per_rev, config.speed_window_ns) {}

MotorController::MotorController(can::Wheel wheel, hal::CanBus& bus, DiffDrivePlant& plant)
    : MotorController(
          wheel, bus, plant,
          motor_controller_config(plant.params(), plant.straight_line_inertia_kg_m2())) {}

void MotorController::boot(hal::TimeNs now_ns) {
  booted_ = true;
  boot_ns_ = now_ns;
  last_control_ns_ = now_ns;
  // The timeout counts from power-up: a node that never hears a command reports it after
  // command_timeout_ns like one whose commands stopped.
  last_valid_command_ns_ = now_ns;
  next_feedback_ns_ = now_ns;
  next_heartbeat_ns_ = now_ns;
}

void MotorController::step(hal::TimeNs now_ns) {
  if (!booted_) boot(now_ns);
  hal::CanFrame frame;
  for (int i = 0; i < kMaxFramesPerStep && bus_.receive(frame, 0) == hal::CanStatus::kOk; ++i) {
    handle_frame(frame, now_ns);
  }
  update_timeout(now_ns);
  control(now_ns);
  if (now_ns >= next_feedback_ns_) {
    send_feedback();
    next_feedback_ns_ += config_.feedback_period_ns;
    // After a gap in the calls, resume the period instead of sending a burst.
    if (next_feedback_ns_ <= now_ns) next_feedback_ns_ = now_ns + config_.feedback_period_ns;
  }
  if (now_ns >= next_heartbeat_ns_) {
    send_heartbeat(now_ns);
    next_heartbeat_ns_ += config_.heartbeat_period_ns;
    if (next_heartbeat_ns_ <= now_ns) next_heartbeat_ns_ = now_ns + config_.heartbeat_period_ns;
  }
}

void MotorController::handle_frame(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  if (!booted_) boot(now_ns);
  const can::RxResult r = inbox_.accept(frame, now_ns);
  const bool is_cmd = r.stream == kCmdStream || r.stream == kSyncStream;
  switch (r.verdict) {
    case can::RxVerdict::kAccepted:
      if (r.stream == kSyncStream) {
        on_sync(frame, now_ns);
      } else if (is_cmd) {
        on_command(frame, now_ns);
      } else {
        on_estop(frame, true);
      }
      break;
    case can::RxVerdict::kE2eRejected:
      e2e_fault_ = true;
      e2e_fault_reported_ = false;
      if (is_cmd) {
        ++counters_.command_rejected;
      } else if (crc_intact(r.e2e)) {
        on_estop(frame, false);
      }
      break;
    case can::RxVerdict::kWrongLength:
      if (is_cmd) ++counters_.command_rejected;
      break;
    case can::RxVerdict::kUnknownId:  // the other node's traffic, the firmware's others
    case can::RxVerdict::kBadFrame:
      break;
  }
}

void MotorController::note_refused() {
  e2e_fault_ = true;
  e2e_fault_reported_ = false;
}

// A sync moves the command freshness on (a restarted firmware's higher trip, or this node's
// first after its own start). One that fails is refused and reported like a command.
void MotorController::on_sync(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  if (secoc_.verify_sync(frame, now_ns) == can::SecOcStatus::kOk) {
    ++counters_.syncs_accepted;
    return;
  }
  ++counters_.syncs_rejected;
  note_refused();
}

void MotorController::on_command(const hal::CanFrame& frame, hal::TimeNs now_ns) {
  const can::SecOcStatus auth = secoc_.verify(frame, now_ns);  // with attempt limiting
  if (auth == can::SecOcStatus::kNotSynced) {
    // Waiting for the sender's next sync after this node's start: expected, not an error
    // (no FaultE2E, not in the heartbeat's E2EErrors); the node brakes meanwhile.
    ++counters_.command_not_synced;
    return;
  }
  if (auth != can::SecOcStatus::kOk) {
    // Ignored: the setpoint stays, and the command timeout brakes if no authentic command
    // follows. Reported like an E2E failure (FaultE2E, heartbeat E2EErrors).
    ++counters_.command_rejected;
    if (auth == can::SecOcStatus::kReplayed) ++counters_.command_replayed;
    if (auth == can::SecOcStatus::kNoKey) ++counters_.command_unkeyed;
    if (auth == can::SecOcStatus::kBadMac || auth == can::SecOcStatus::kBadFrame)
      ++counters_.command_spoofed;
    if (auth == can::SecOcStatus::kLockedOut) ++counters_.command_locked_out;
    note_refused();
    return;
  }
  can::WheelCommand cmd;
  if (can::decode(frame, cmd) != can::DecodeStatus::kOk) {
    inbox_.note_decode_error();
    ++counters_.command_rejected;
    return;
  }
  const double wanted_rad_s =
      wheel_ == can::Wheel::kLeft ? cmd.left_omega_rad_s : cmd.right_omega_rad_s;
  enabled_ = cmd.enable;
  setpoint_rad_s_ =
      enabled_ ? std::clamp(wanted_rad_s, -config_.max_wheel_rad_s, config_.max_wheel_rad_s) : 0.0;
  last_valid_command_ns_ = now_ns;
  any_command_ = true;
  ++counters_.commands_applied;
  if (e2e_fault_reported_) e2e_fault_ = false;
}

void MotorController::on_estop(const hal::CanFrame& frame, bool fully_accepted) {
  can::EStop e;
  if (can::decode(frame, e) != can::DecodeStatus::kOk) {
    inbox_.note_decode_error();
    return;
  }
  if (e.latch) {
    if (!estop_) ++counters_.estops_engaged;
    estop_ = true;
  } else if (fully_accepted) {
    estop_ = false;
  }
}

void MotorController::update_timeout(hal::TimeNs now_ns) {
  const bool timed_out = now_ns - last_valid_command_ns_ > config_.command_timeout_ns;
  if (timed_out && !timed_out_ && any_command_) {
    command_timeouts_ = saturate_u16(std::int64_t{command_timeouts_} + 1);
    // The command freshness is not reset here: a reset would let a recorded command be
    // replayed after any pause (SECOC.md, resynchronisation).
  }
  timed_out_ = timed_out;
}

void MotorController::control(hal::TimeNs now_ns) {
  const hal::TimeNs dt_ns = now_ns - last_control_ns_;
  last_control_ns_ = now_ns;
  const double omega_rad_s = speed_.update(now_ns, plant_.encoder_ticks()[side_]);
  const bool braking = !any_command_ || timed_out_ || estop_;
  target_rad_s_ = braking ? 0.0 : setpoint_rad_s_;
  const MotorOutput motor = plant_.motor()[side_];
  const int current_limit = motor.current_limited ? (motor.current_a > 0.0 ? 1 : -1) : 0;
  if (dt_ns > 0) {
    const double dt_s = static_cast<double>(dt_ns) * 1e-9;
    voltage_v_ = pi_.update(target_rad_s_, omega_rad_s, dt_s, current_limit);
    const bool stalling =
        motor.current_limited && std::abs(omega_rad_s) < config_.stall_omega_rad_s;
    stall_ns_ = stalling ? stall_ns_ + dt_ns : 0;
    stall_ = stall_ns_ >= config_.stall_time_ns;
  }
  plant_.set_motor_voltage_v(side_, voltage_v_);
}

can::McState MotorController::state() const {
  if (!any_command_) return can::McState::kBoot;
  if (estop_ || timed_out_) return can::McState::kBraking;
  if (stall_) return can::McState::kFault;
  return can::McState::kOperational;
}

can::WheelFaults MotorController::faults() const {
  can::WheelFaults f;
  f.command_timeout = timed_out_;
  f.e2e_error = e2e_fault_;
  f.stall = stall_;
  f.encoder = false;  // the simulated encoder does not fail
  return f;
}

void MotorController::send_feedback() {
  can::WheelFeedback fb;
  fb.encoder_ticks = plant_.encoder_ticks()[side_];
  fb.omega_rad_s = speed_.omega_rad_s();
  fb.faults = faults();
  if (e2e_fault_) e2e_fault_reported_ = true;
  hal::CanFrame f = can::encode(fb, wheel_);
  send(f, feedback_e2e_);
  ++counters_.feedback_sent;
}

void MotorController::send_heartbeat(hal::TimeNs now_ns) {
  can::McHeartbeat hb;
  hb.state = state();
  hb.e2e_errors =
      saturate_u16(std::int64_t{inbox_.counters().e2e_rejected} + secoc_.counters().rejected());
  hb.command_timeouts = command_timeouts_;
  hb.uptime_s = saturate_u16((now_ns - boot_ns_) / hal::kNsPerS);
  hal::CanFrame f = can::encode(hb, wheel_);
  send(f, heartbeat_e2e_);
  ++counters_.heartbeats_sent;
}

void MotorController::send(hal::CanFrame& frame, can::E2eSender& e2e) {
  e2e.protect(frame);
  if (bus_.send(frame) != hal::CanStatus::kOk) ++counters_.tx_failed;
}

}  // namespace parallax::sim
