// The firmware's DDS telemetry sink, run by the telemetry drain thread (never the control
// loop, which only pushes records into the lock-free queue):
//   write(): a record -> DdsTelemetry's samples: rt/cmd_vel and rt/odom from every record
//            (decisions ~10 Hz while driving, transitions, diagnostics 1 Hz), plus
//            rt/parallax/decision and rt/parallax/detections from a decision record and
//            rt/diagnostics from a diagnostics or transition record;
//   poll():  once per drain pass, rt/goal_pose and rt/parallax/estop through DdsTelemetry's
//            validation; what is accepted goes to the control task as an OperatorCommand
//            through a DoubleBuffer (neither side ever waits). Rejected inputs are counted
//            there (rt/diagnostics, "parallax: commands") and change nothing.
// Time: ROS stamps are firmware time + stamp_offset_ns, and goals are validated against the
// firmware clock + the same offset, so a sender that echoes the odometry's stamps (or a ROS
// node on system time, in real time) passes the age check. Under lockstep the offset is 0
// and the stamps are simulation time.
#pragma once

#include <cstdint>

#include "firmware/channels/task_channels.hpp"
#include "firmware/config/robot_params.hpp"
#include "firmware/exec/double_buffer.hpp"
#include "firmware/telemetry/dds/dds_telemetry.hpp"
#include "firmware/telemetry/telemetry_sink.hpp"
#include "hal/clock.hpp"

namespace parallax::telemetry::dds {

struct DdsSinkConfig {
  DdsTelemetryConfig telemetry{};
  hal::TimeNs stamp_offset_ns = 0;  // ROS stamp = firmware time + this
  // Left camera as a pinhole from its HFOV, for the detections' positions in the camera's
  // optical frame (x right, y down, z forward = the box's stereo depth).
  // The default robot's camera (robot_params.hpp); parallax-fw sets its robot's.
  double image_width_px = config::kDefaultRobot.camera.width_px;
  double image_height_px = config::kDefaultRobot.camera.height_px;
  double hfov_rad = config::kDefaultRobot.camera.hfov_rad;
};

struct DdsSinkCounters {
  std::uint64_t records = 0;
  std::uint64_t goals_forwarded = 0;   // accepted goals handed to the control task
  std::uint64_t estops_forwarded = 0;  // accepted engages handed to the control task
  std::uint64_t releases_ignored = 0;  // accepted "false": a release needs an operator reset
};

class DdsSink final : public TelemetrySink {
 public:
  // clock: the firmware clock (now_ns() is read from the drain thread: both backends'
  // clocks are safe to read from any thread). commands: written by poll() only.
  DdsSink(const DdsSinkConfig& config, const hal::Clock& clock,
          exec::DoubleBuffer<channels::OperatorCommand>& commands);
  DdsSink(const DdsSink&) = delete;
  DdsSink& operator=(const DdsSink&) = delete;

  [[nodiscard]] bool ok() const { return dds_.ok(); }
  void write(const TelemetryRecord& r) override;
  void flush() override {}
  void poll() override;

  [[nodiscard]] const DdsTelemetry& dds() const { return dds_; }
  [[nodiscard]] const DdsSinkCounters& counters() const { return counters_; }

 private:
  void publish_pose(const TelemetryRecord& r);
  void publish_decision(const TelemetryRecord& r);
  void publish_diagnostics(const TelemetryRecord& r);

  DdsSinkConfig cfg_;
  const hal::Clock& clock_;
  exec::DoubleBuffer<channels::OperatorCommand>& commands_out_;
  DdsTelemetry dds_;
  channels::OperatorCommand commands_{};
  DdsSinkCounters counters_{};
  // Kept from transition and diagnostics records for the next rt/diagnostics.
  std::uint8_t last_cause_ = 0;
  std::uint32_t transitions_ = 0;
  Diagnostics last_diagnostics_{};
  // Sample storage, filled in place (DetectionsSample is ~1.6 KiB: not on the stack).
  DecisionSample decision_{};
  DetectionsSample detections_{};
  DiagnosticsSample diagnostics_{};
};

}  // namespace parallax::telemetry::dds
