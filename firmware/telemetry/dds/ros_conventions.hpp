// How ROS 2 names things on the DDS wire, and the topics Parallax uses.
//
// ROS 2 (rmw_cyclonedds_cpp) maps a ROS topic "/name" to the DDS topic "rt/name" and a
// message pkg/msg/Name to the DDS type "pkg::msg::dds_::Name_", serialised as plain XCDR1
// (classic CDR, little-endian encapsulation 0x0001) of a final struct. A DDS endpoint with
// the same topic name, type name, layout and compatible QoS is indistinguishable from a
// ROS 2 node's to the other side (ros2 topic echo / pub / RViz).
#pragma once

namespace parallax::telemetry::dds {

// Published by the firmware.
inline constexpr const char* kTopicCmdVel = "rt/cmd_vel";  // geometry_msgs/Twist
inline constexpr const char* kTopicOdom = "rt/odom";       // nav_msgs/Odometry
inline constexpr const char* kTopicDetections =
    "rt/parallax/detections";  // vision_msgs/Detection2DArray
inline constexpr const char* kTopicDecision = "rt/parallax/decision";  // parallax_msgs/Decision
inline constexpr const char* kTopicDiagnostics =
    "rt/diagnostics";  // diagnostic_msgs/DiagnosticArray
// Subscribed by the firmware.
inline constexpr const char* kTopicGoalPose = "rt/goal_pose";    // geometry_msgs/PoseStamped
inline constexpr const char* kTopicEstop = "rt/parallax/estop";  // std_msgs/Bool

// Frames (REP 105 names). The arena's world frame is "odom": there is no localisation, the
// odometry starts at the arena's start pose, so odom and the arena coincide.
inline constexpr const char* kWorldFrame = "odom";
inline constexpr const char* kBaseFrame = "base_link";
inline constexpr const char* kCameraFrame = "camera_left_optical_frame";

// ROS 2's default domain (ROS_DOMAIN_ID unset).
inline constexpr unsigned kRosDefaultDomain = 0;

}  // namespace parallax::telemetry::dds
