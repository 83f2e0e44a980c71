// Plain samples <-> the idlc-generated C structs of the small ROS 2 messages. No heap: the
// strings a filled message points to are static literals. Used by DdsTelemetry and by
// tests; the structs come from the parallax_ros_msgs library (built from ros_idl/).
#pragma once

#include "builtin_interfaces/msg/Time.h"
#include "firmware/telemetry/dds/input_validation.hpp"
#include "firmware/telemetry/dds/telemetry_samples.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "parallax_msgs/msg/Decision.h"

namespace parallax::telemetry::dds {

// Cyclone only reads the strings of a sample it writes; the generated structs are not
// const-correct, hence this one cast.
inline char* wire_string(const char* s) {
  return const_cast<char*>(s);
}

builtin_interfaces_msg_dds__Time_ ros_stamp(hal::TimeNs t_ns);

// geometry_msgs/Twist in base_link: linear.x = v, angular.z = w.
geometry_msgs_msg_dds__Twist_ make_twist(double v_m_s, double w_rad_s);

// header.frame_id = odom, child_frame_id = base_link; yaw as a z-axis quaternion.
void fill_odometry(const OdomSample& s, nav_msgs_msg_dds__Odometry_& out);

// header.frame_id = base_link.
void fill_decision(const DecisionSample& s, parallax_msgs_msg_dds__Decision_& out);

// The view of a received PoseStamped that validate_goal() checks (frame_id borrowed from
// the sample: valid while the sample is).
GoalPoseInput goal_input(const geometry_msgs_msg_dds__PoseStamped_& m);

}  // namespace parallax::telemetry::dds
