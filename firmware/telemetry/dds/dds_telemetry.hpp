// The firmware's DDS face, wire-compatible with ROS 2 (ros_conventions.hpp, ros_qos.hpp):
//   publishes  rt/cmd_vel (geometry_msgs/Twist), rt/odom (nav_msgs/Odometry),
//              rt/parallax/detections (vision_msgs/Detection2DArray),
//              rt/parallax/decision (parallax_msgs/Decision),
//              rt/diagnostics (diagnostic_msgs/DiagnosticArray)
//   subscribes rt/goal_pose (geometry_msgs/PoseStamped), rt/parallax/estop (std_msgs/Bool)
// Every received command is validated (input_validation.hpp) before it is returned; a
// rejected one is counted per reason, reported in rt/diagnostics and never returned.
//
// Threading: not thread-safe; every call from one thread, the telemetry drain thread,
// never the control loop (which only pushes records into the lock-free queue). Cyclone
// allocates inside dds_write/dds_take; this class allocates nothing after construction.
#pragma once

#include <cstdint>
#include <memory>

#include "firmware/telemetry/dds/dds_participant.hpp"
#include "firmware/telemetry/dds/diagnostics_message.hpp"
#include "firmware/telemetry/dds/input_validation.hpp"
#include "firmware/telemetry/dds/telemetry_samples.hpp"

namespace parallax::telemetry::dds {

struct DdsTelemetryConfig {
  DdsConfig dds{};
  GoalPolicy goal{};
};

// Both may be set when a stop and a release arrived within one poll: latch the stop first
// (a stop is never lost to a release that followed it); whether a release may then clear it
// is the safety supervisor's decision, not this layer's.
struct EstopCommand {
  bool engage = false;   // at least one accepted "true" since the last poll
  bool release = false;  // the last accepted value was "false"
};

class DdsTelemetry {
 public:
  explicit DdsTelemetry(const DdsTelemetryConfig& config);
  ~DdsTelemetry();
  DdsTelemetry(const DdsTelemetry&) = delete;
  DdsTelemetry& operator=(const DdsTelemetry&) = delete;

  // False when the participant or an endpoint could not be created (bad configuration,
  // no network): every call is then a counted no-op, never a crash.
  [[nodiscard]] bool ok() const;

  // stamp_ns is not carried (Twist has no header) but kept in the signature so every
  // publisher reads alike; the commanded body velocity after the supervisor's scale.
  bool publish_cmd_vel(hal::TimeNs stamp_ns, double v_m_s, double w_rad_s);
  bool publish_odom(const OdomSample& s);
  bool publish_decision(const DecisionSample& s);
  bool publish_detections(const DetectionsSample& s);
  bool publish_diagnostics(const DiagnosticsSample& s);

  // Takes every waiting goal (up to a batch), validates each against now_ns; returns true
  // and the newest accepted one, if any.
  bool poll_goal(hal::TimeNs now_ns, GoalCommand& out);
  // Takes every waiting estop message; true if any was accepted.
  bool poll_estop(EstopCommand& out);

  [[nodiscard]] const CommandStats& command_stats() const;
  // Subscribers matched on rt/cmd_vel, and publishers matched on rt/goal_pose (for a
  // monitor's "connected", and for tests that must wait for discovery).
  [[nodiscard]] std::uint32_t cmd_vel_subscribers() const;
  [[nodiscard]] std::uint32_t odom_subscribers() const;
  [[nodiscard]] std::uint32_t goal_publishers() const;
  [[nodiscard]] std::uint32_t estop_publishers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;  // created once, in the constructor
};

}  // namespace parallax::telemetry::dds
