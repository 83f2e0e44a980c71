// One telemetry record: what the firmware publishes per decision, per supervisor transition
// and as periodic diagnostics. Fixed size, trivially copyable (it travels through the SPSC
// queue); a sink (JSON lines now, DDS later) turns it into its wire form off the hot path.
#pragma once

#include <cstdint>

#include "firmware/app/app_channels.hpp"
#include "firmware/control/odometry.hpp"
#include "hal/clock.hpp"

namespace parallax::telemetry {

enum class RecordKind : std::uint8_t {
  kDecision,     // the first wheel command that used a new decision
  kTransition,   // the safety supervisor changed state
  kDiagnostics,  // once per second: counters
};

struct Diagnostics {
  std::uint64_t control_cycles = 0;
  std::uint64_t can_rx_frames = 0;
  std::uint64_t can_tx_frames = 0;
  std::uint64_t can_errors = 0;
  std::uint64_t e2e_errors = 0;
  std::uint64_t frames = 0;
  std::uint64_t frames_dropped_late = 0;
  std::uint64_t decisions = 0;
  std::uint64_t telemetry_dropped = 0;
};

struct TelemetryRecord {
  RecordKind kind = RecordKind::kDiagnostics;
  std::uint8_t supervisor_state = 0;  // exec::SafetyState
  std::uint8_t previous_state = 0;    // kTransition: the state left
  std::uint8_t cause = 0;             // kTransition: exec::SafetyCause
  hal::TimeNs t_ns = 0;
  control::Pose2 pose{};  // odometry pose at t_ns
  double v_m_s = 0.0;     // commanded body velocity at t_ns (after scale, ramp)
  double w_rad_s = 0.0;
  app::Decision decision{};   // kDecision
  Diagnostics diagnostics{};  // kDiagnostics
};

}  // namespace parallax::telemetry
