// Typed messages of the Parallax bus and their codec. Encoding fills every signal, then
// the E2E counter and CRC; decoding checks id, DLC and every signal's DBC range. E2E
// checking is separate (E2eReceiver) because it is per stream, not per frame.
#pragma once

#include <cstdint>

#include "firmware/can/e2e.hpp"
#include "firmware/can/protocol.hpp"
#include "hal/can_frame.hpp"

namespace parallax::can {

enum class Wheel : std::uint8_t { kLeft = 0, kRight = 1 };

struct WheelCommand {
  double left_omega_rad_s = 0.0;
  double right_omega_rad_s = 0.0;
  bool enable = false;
};

// Fault bits reported by a motor controller (DBC WheelFb*_Fault*).
struct WheelFaults {
  bool command_timeout = false;  // no valid command for 200 ms: braking to zero
  bool e2e_error = false;        // the last command failed its E2E check
  bool stall = false;            // current limit with no motion
  bool encoder = false;          // encoder signal implausible
  [[nodiscard]] bool any() const { return command_timeout || e2e_error || stall || encoder; }
};

struct WheelFeedback {
  std::int32_t encoder_ticks = 0;  // wraps at 32 bits; consumers take differences
  double omega_rad_s = 0.0;
  WheelFaults faults{};
};

enum class McState : std::uint8_t { kBoot = 0, kOperational = 1, kBraking = 2, kFault = 3 };

struct McHeartbeat {
  McState state = McState::kBoot;
  std::uint16_t e2e_errors = 0;
  std::uint16_t command_timeouts = 0;
  std::uint16_t uptime_s = 0;
};

enum class EStopReason : std::uint8_t {
  kNone = 0,
  kOperator = 1,
  kSupervisor = 2,
  kCollision = 3,
  kRemote = 4
};

struct EStop {
  bool latch = false;  // true engages, false requests release
  EStopReason reason = EStopReason::kNone;
  std::uint8_t source_node = 0;
};

// OP_RESET: the operator asks to leave SAFE_STOP (firmware/exec/SAFETY.md). Secured like
// WHEEL_CMD: pass the encoded frame through a SecOcSender (firmware/can/SECOC.md).
struct OperatorReset {
  bool request = false;  // true: reset requested (false frames are authenticated no-ops)
  std::uint8_t source_node = 0;
};

enum class DecodeStatus : std::uint8_t {
  kOk,
  kWrongId,      // frame is not this message
  kWrongLength,  // DLC differs from the DBC
  kOutOfRange,   // a signal decoded outside its DBC limits
  kBadFrame,     // extended, remote or error frame where a data frame was expected
};
const char* to_string(DecodeStatus s);

// Encoders return the frame without E2E fields; pass it through E2eSender::protect().
// `clamped` (optional) is set when a value had to be saturated to its DBC range.
hal::CanFrame encode(const WheelCommand& m, bool* clamped = nullptr);
hal::CanFrame encode(const WheelFeedback& m, Wheel wheel, bool* clamped = nullptr);
hal::CanFrame encode(const McHeartbeat& m, Wheel wheel);
hal::CanFrame encode(const EStop& m);
hal::CanFrame encode(const OperatorReset& m);

DecodeStatus decode(const hal::CanFrame& f, WheelCommand& out);
DecodeStatus decode(const hal::CanFrame& f, Wheel wheel, WheelFeedback& out);
DecodeStatus decode(const hal::CanFrame& f, Wheel wheel, McHeartbeat& out);
DecodeStatus decode(const hal::CanFrame& f, EStop& out);
DecodeStatus decode(const hal::CanFrame& f, OperatorReset& out);

constexpr std::uint32_t feedback_id(Wheel w) {
  return w == Wheel::kLeft ? ids::kWheelFbLeft : ids::kWheelFbRight;
}
constexpr std::uint32_t heartbeat_id(Wheel w) {
  return w == Wheel::kLeft ? ids::kHeartbeatLeft : ids::kHeartbeatRight;
}
// The E2E data id of a message id (0 when the id is not in the protocol).
constexpr std::uint16_t e2e_data_id(std::uint32_t id) {
  const MessageSpec* m = find_message(id);
  return m != nullptr ? m->e2e_data_id : 0;
}

}  // namespace parallax::can
