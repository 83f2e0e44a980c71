#include "firmware/can/messages.hpp"

namespace parallax::can {

namespace {

const MessageSpec& spec_of(std::uint32_t id) {
  return *find_message(id);
}

// Builds frames signal by signal; remembers whether anything was clamped.
class FrameWriter {
 public:
  explicit FrameWriter(const MessageSpec& m) : spec_(m) {
    frame_.can_id = m.id;
    frame_.len = m.dlc;
  }
  FrameWriter& set(std::string_view name, double value) {
    const SignalSpec* s = find_signal(spec_, name);
    if (s != nullptr && !encode_physical(data_, *s, value)) clamped_ = true;
    return *this;
  }
  hal::CanFrame finish(bool* clamped) {
    frame_.data = data_;
    if (clamped != nullptr) *clamped = clamped_;
    return frame_;
  }

 private:
  const MessageSpec& spec_;
  hal::CanFrame frame_{};
  Payload data_{};
  bool clamped_ = false;
};

class FrameReader {
 public:
  FrameReader(const hal::CanFrame& f, const MessageSpec& m) : spec_(m), data_(f.data) {
    if (f.is_error() || f.is_remote() || f.is_extended()) {
      status_ = DecodeStatus::kBadFrame;
    } else if (f.id() != m.id) {
      status_ = DecodeStatus::kWrongId;
    } else if (f.len != m.dlc) {
      status_ = DecodeStatus::kWrongLength;
    }
  }
  double get(std::string_view name) {
    double v = 0.0;
    const SignalSpec* s = find_signal(spec_, name);
    if (s == nullptr) return 0.0;
    if (!decode_physical(data_, *s, v) && status_ == DecodeStatus::kOk) {
      status_ = DecodeStatus::kOutOfRange;
    }
    return v;
  }
  [[nodiscard]] bool ok() const { return status_ == DecodeStatus::kOk; }
  [[nodiscard]] DecodeStatus status() const { return status_; }

 private:
  const MessageSpec& spec_;
  Payload data_;
  DecodeStatus status_ = DecodeStatus::kOk;
};

bool flag(double v) {
  return v > 0.5;
}

}  // namespace

hal::CanFrame encode(const WheelCommand& m, bool* clamped) {
  return FrameWriter(spec_of(ids::kWheelCmd))
      .set("Enable", m.enable ? 1 : 0)
      .set("LeftOmega", m.left_omega_rad_s)
      .set("RightOmega", m.right_omega_rad_s)
      .finish(clamped);
}

hal::CanFrame encode(const WheelFeedback& m, Wheel wheel, bool* clamped) {
  return FrameWriter(spec_of(feedback_id(wheel)))
      .set("FaultCmdTimeout", m.faults.command_timeout ? 1 : 0)
      .set("FaultE2E", m.faults.e2e_error ? 1 : 0)
      .set("FaultStall", m.faults.stall ? 1 : 0)
      .set("FaultEncoder", m.faults.encoder ? 1 : 0)
      .set("Ticks", m.encoder_ticks)
      .set("Omega", m.omega_rad_s)
      .finish(clamped);
}

hal::CanFrame encode(const McHeartbeat& m, Wheel wheel) {
  return FrameWriter(spec_of(heartbeat_id(wheel)))
      .set("State", static_cast<double>(m.state))
      .set("E2EErrors", m.e2e_errors)
      .set("CmdTimeouts", m.command_timeouts)
      .set("Uptime", m.uptime_s)
      .finish(nullptr);
}

hal::CanFrame encode(const EStop& m) {
  return FrameWriter(spec_of(ids::kEStop))
      .set("Latch", m.latch ? 1 : 0)
      .set("Reason", static_cast<double>(m.reason))
      .set("Source", m.source_node)
      .finish(nullptr);
}

hal::CanFrame encode(const OperatorReset& m) {
  return FrameWriter(spec_of(ids::kOperatorReset))
      .set("Request", m.request ? 1 : 0)
      .set("Source", m.source_node)
      .finish(nullptr);
}

DecodeStatus decode(const hal::CanFrame& f, WheelCommand& out) {
  FrameReader r(f, spec_of(ids::kWheelCmd));
  if (!r.ok()) return r.status();
  WheelCommand m;
  m.enable = flag(r.get("Enable"));
  m.left_omega_rad_s = r.get("LeftOmega");
  m.right_omega_rad_s = r.get("RightOmega");
  if (r.ok()) out = m;
  return r.status();
}

DecodeStatus decode(const hal::CanFrame& f, Wheel wheel, WheelFeedback& out) {
  FrameReader r(f, spec_of(feedback_id(wheel)));
  if (!r.ok()) return r.status();
  WheelFeedback m;
  m.faults.command_timeout = flag(r.get("FaultCmdTimeout"));
  m.faults.e2e_error = flag(r.get("FaultE2E"));
  m.faults.stall = flag(r.get("FaultStall"));
  m.faults.encoder = flag(r.get("FaultEncoder"));
  m.encoder_ticks = static_cast<std::int32_t>(r.get("Ticks"));
  m.omega_rad_s = r.get("Omega");
  if (r.ok()) out = m;
  return r.status();
}

DecodeStatus decode(const hal::CanFrame& f, Wheel wheel, McHeartbeat& out) {
  FrameReader r(f, spec_of(heartbeat_id(wheel)));
  if (!r.ok()) return r.status();
  McHeartbeat m;
  const auto state = static_cast<std::uint8_t>(r.get("State"));
  m.e2e_errors = static_cast<std::uint16_t>(r.get("E2EErrors"));
  m.command_timeouts = static_cast<std::uint16_t>(r.get("CmdTimeouts"));
  m.uptime_s = static_cast<std::uint16_t>(r.get("Uptime"));
  if (state > static_cast<std::uint8_t>(McState::kFault)) return DecodeStatus::kOutOfRange;
  m.state = static_cast<McState>(state);
  if (r.ok()) out = m;
  return r.status();
}

DecodeStatus decode(const hal::CanFrame& f, EStop& out) {
  FrameReader r(f, spec_of(ids::kEStop));
  if (!r.ok()) return r.status();
  EStop m;
  m.latch = flag(r.get("Latch"));
  const auto reason = static_cast<std::uint8_t>(r.get("Reason"));
  m.source_node = static_cast<std::uint8_t>(r.get("Source"));
  if (reason > static_cast<std::uint8_t>(EStopReason::kRemote)) return DecodeStatus::kOutOfRange;
  m.reason = static_cast<EStopReason>(reason);
  if (r.ok()) out = m;
  return r.status();
}

DecodeStatus decode(const hal::CanFrame& f, OperatorReset& out) {
  FrameReader r(f, spec_of(ids::kOperatorReset));
  if (!r.ok()) return r.status();
  OperatorReset m;
  m.request = flag(r.get("Request"));
  m.source_node = static_cast<std::uint8_t>(r.get("Source"));
  if (r.ok()) out = m;
  return r.status();
}

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kWrongId:
      return "wrong-id";
    case DecodeStatus::kWrongLength:
      return "wrong-length";
    case DecodeStatus::kOutOfRange:
      return "out-of-range";
    case DecodeStatus::kBadFrame:
      return "bad-frame";
  }
  return "?";
}

}  // namespace parallax::can
