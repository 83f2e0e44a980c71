// What parallax-monitor knows about the robot: the newest sample of each topic, copied out
// of the DDS sample into plain values, and when it arrived.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "parallax_msgs/msg/Decision.h"
#include "vision_msgs/msg/Detection2DArray.h"

namespace parallax::monitor {

using Clock_ns = std::int64_t;  // the monitor's monotonic clock

struct Seen {
  std::uint64_t count = 0;
  Clock_ns last_ns = 0;  // valid when count > 0
};

struct OdomView {
  double stamp_s = 0.0;
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0, v_m_s = 0.0, w_rad_s = 0.0;
};

struct CmdVelView {
  double v_m_s = 0.0, w_rad_s = 0.0;
};

struct DecisionView {
  double stamp_s = 0.0;
  std::uint64_t index = 0;
  std::array<float, 7> state{};
  std::array<float, 5> q{};
  int action = 0;
  double v_m_s = 0.0, w_rad_s = 0.0;
};

struct DetectionView {
  std::string class_id;
  double score = 0.0;
  double cx_px = 0.0, cy_px = 0.0, w_px = 0.0, h_px = 0.0;
  bool has_position = false;
  double x_m = 0.0, y_m = 0.0;
};

struct StatusView {
  std::string name;
  int level = 0;
  std::string message;
  std::vector<std::pair<std::string, std::string>> values;
};

struct MonitorState {
  Seen odom_seen, cmd_vel_seen, decision_seen, detections_seen, diagnostics_seen;
  OdomView odom;
  CmdVelView cmd_vel;
  DecisionView decision;
  std::vector<DetectionView> detections;
  std::vector<StatusView> diagnostics;

  void on_odom(const nav_msgs_msg_dds__Odometry_& m, Clock_ns now);
  void on_cmd_vel(const geometry_msgs_msg_dds__Twist_& m, Clock_ns now);
  void on_decision(const parallax_msgs_msg_dds__Decision_& m, Clock_ns now);
  void on_detections(const vision_msgs_msg_dds__Detection2DArray_& m, Clock_ns now);
  void on_diagnostics(const diagnostic_msgs_msg_dds__DiagnosticArray_& m, Clock_ns now);
};

}  // namespace parallax::monitor
