#include "tools/monitor/monitor_state.hpp"

#include <cmath>

namespace parallax::monitor {

namespace {

double seconds(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec);
}

std::string text(const char* s) {
  return s != nullptr ? std::string(s) : std::string();
}

void mark(Seen& s, Clock_ns now) {
  ++s.count;
  s.last_ns = now;
}

}  // namespace

void MonitorState::on_odom(const nav_msgs_msg_dds__Odometry_& m, Clock_ns now) {
  mark(odom_seen, now);
  const auto& q = m.pose.pose.orientation;
  odom.stamp_s = seconds(m.header.stamp);
  odom.x_m = m.pose.pose.position.x;
  odom.y_m = m.pose.pose.position.y;
  odom.yaw_rad = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  odom.v_m_s = m.twist.twist.linear.x;
  odom.w_rad_s = m.twist.twist.angular.z;
}

void MonitorState::on_cmd_vel(const geometry_msgs_msg_dds__Twist_& m, Clock_ns now) {
  mark(cmd_vel_seen, now);
  cmd_vel.v_m_s = m.linear.x;
  cmd_vel.w_rad_s = m.angular.z;
}

void MonitorState::on_decision(const parallax_msgs_msg_dds__Decision_& m, Clock_ns now) {
  mark(decision_seen, now);
  decision.stamp_s = seconds(m.header.stamp);
  decision.index = m.decision_index;
  for (std::size_t i = 0; i < decision.state.size(); ++i)
    decision.state[i] = m.state[i];
  for (std::size_t i = 0; i < decision.q.size(); ++i)
    decision.q[i] = m.q_values[i];
  decision.action = m.action;
  decision.v_m_s = m.linear_velocity;
  decision.w_rad_s = m.angular_velocity;
}

void MonitorState::on_detections(const vision_msgs_msg_dds__Detection2DArray_& m, Clock_ns now) {
  mark(detections_seen, now);
  detections.clear();
  for (std::uint32_t i = 0; i < m.detections._length; ++i) {
    const auto& d = m.detections._buffer[i];
    DetectionView v;
    if (d.results._length > 0) {
      const auto& h = d.results._buffer[0];
      v.class_id = text(h.hypothesis.class_id);
      v.score = h.hypothesis.score;
      v.has_position = h.pose.covariance[0] >= 0.0;
      v.x_m = h.pose.pose.position.x;
      v.y_m = h.pose.pose.position.y;
    }
    v.cx_px = d.bbox.center.position.x;
    v.cy_px = d.bbox.center.position.y;
    v.w_px = d.bbox.size_x;
    v.h_px = d.bbox.size_y;
    detections.push_back(std::move(v));
  }
}

void MonitorState::on_diagnostics(const diagnostic_msgs_msg_dds__DiagnosticArray_& m,
                                  Clock_ns now) {
  mark(diagnostics_seen, now);
  diagnostics.clear();
  for (std::uint32_t i = 0; i < m.status._length; ++i) {
    const auto& s = m.status._buffer[i];
    StatusView v;
    v.name = text(s.name);
    v.level = s.level;
    v.message = text(s.message);
    for (std::uint32_t k = 0; k < s.values._length; ++k) {
      v.values.emplace_back(text(s.values._buffer[k].key), text(s.values._buffer[k].value));
    }
    diagnostics.push_back(std::move(v));
  }
}

}  // namespace parallax::monitor
