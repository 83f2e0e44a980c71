#include "firmware/telemetry/dds/ros_messages.hpp"

#include <cmath>
#include <cstring>

#include "firmware/telemetry/dds/ros_conventions.hpp"
#include "firmware/telemetry/dds/ros_time.hpp"

namespace parallax::telemetry::dds {

namespace {

constexpr std::size_t kCov = 36;
constexpr std::size_t cov_index(std::size_t row, std::size_t col) {
  return row * 6 + col;
}

}  // namespace

builtin_interfaces_msg_dds__Time_ ros_stamp(hal::TimeNs t_ns) {
  const RosTime t = to_ros_time(t_ns);
  return {t.sec, t.nanosec};
}

geometry_msgs_msg_dds__Twist_ make_twist(double v_m_s, double w_rad_s) {
  geometry_msgs_msg_dds__Twist_ t{};
  t.linear.x = v_m_s;
  t.angular.z = w_rad_s;
  return t;
}

void fill_odometry(const OdomSample& s, nav_msgs_msg_dds__Odometry_& out) {
  out = nav_msgs_msg_dds__Odometry_{};
  out.header.stamp = ros_stamp(s.stamp_ns);
  out.header.frame_id = wire_string(kWorldFrame);
  out.child_frame_id = wire_string(kBaseFrame);
  out.pose.pose.position.x = s.x_m;
  out.pose.pose.position.y = s.y_m;
  out.pose.pose.orientation.z = std::sin(0.5 * s.yaw_rad);
  out.pose.pose.orientation.w = std::cos(0.5 * s.yaw_rad);
  static_assert(sizeof(out.pose.covariance) / sizeof(double) == kCov);
  out.pose.covariance[cov_index(0, 0)] = s.var_x_m2;
  out.pose.covariance[cov_index(1, 1)] = s.var_y_m2;
  out.pose.covariance[cov_index(5, 5)] = s.var_yaw_rad2;
  out.twist.twist.linear.x = s.v_m_s;
  out.twist.twist.angular.z = s.w_rad_s;
  out.twist.covariance[cov_index(0, 0)] = s.var_v_m2_s2;
  out.twist.covariance[cov_index(5, 5)] = s.var_w_rad2_s2;
}

void fill_decision(const DecisionSample& s, parallax_msgs_msg_dds__Decision_& out) {
  static_assert(sizeof(out.state) == sizeof(s.state), "Decision.msg state size");
  static_assert(sizeof(out.q_values) == sizeof(s.q_values), "Decision.msg q_values size");
  out = parallax_msgs_msg_dds__Decision_{};
  out.header.stamp = ros_stamp(s.stamp_ns);
  out.header.frame_id = wire_string(kBaseFrame);
  out.decision_index = s.decision_index;
  std::memcpy(out.state, s.state.data(), sizeof(out.state));
  std::memcpy(out.q_values, s.q_values.data(), sizeof(out.q_values));
  out.action = s.action;
  out.linear_velocity = s.v_m_s;
  out.angular_velocity = s.w_rad_s;
}

GoalPoseInput goal_input(const geometry_msgs_msg_dds__PoseStamped_& m) {
  GoalPoseInput in;
  in.stamp_sec = m.header.stamp.sec;
  in.stamp_nanosec = m.header.stamp.nanosec;
  in.frame_id = m.header.frame_id != nullptr ? std::string_view(m.header.frame_id) : "";
  in.x_m = m.pose.position.x;
  in.y_m = m.pose.position.y;
  in.z_m = m.pose.position.z;
  in.qx = m.pose.orientation.x;
  in.qy = m.pose.orientation.y;
  in.qz = m.pose.orientation.z;
  in.qw = m.pose.orientation.w;
  return in;
}

}  // namespace parallax::telemetry::dds
