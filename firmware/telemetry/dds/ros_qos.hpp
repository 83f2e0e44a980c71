// The QoS ROS 2 gives a topic by default, the way rmw_cyclonedds_cpp spells it in DDS.
//
// rclcpp's default profile (rmw_qos_profile_default) is reliable, keep-last 10, volatile,
// automatic liveliness with an infinite lease, no deadline or lifespan. rmw_cyclonedds_cpp
// (rmw_cyclonedds_cpp/src/rmw_node.cpp, create_readwrite_qos()) turns it into:
//   dds_qset_writer_data_lifecycle(qos, false)            autodispose off
//   dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth)
//   dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_INFINITY)
//   dds_qset_durability(qos, DDS_DURABILITY_VOLATILE)
//   dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY)
// We do the same with two deliberate differences that no peer can see (neither is part of
// the requested/offered matching): the writer's max_blocking_time is bounded (a reliable
// writer whose reader stalls must not stall the telemetry thread forever; a write that
// times out is counted and dropped), and the data representation is pinned to XCDR1 (what
// ROS 2 serialises), not left to the library's default.
#pragma once

#include <dds/dds.h>

namespace parallax::telemetry::dds {

inline constexpr int kRosDefaultDepth = 10;
inline constexpr dds_duration_t kWriterMaxBlocking = DDS_MSECS(20);

// Caller owns the result (dds_delete_qos). Never null (dds_create_qos aborts on OOM).
dds_qos_t* make_ros_default_qos(int depth = kRosDefaultDepth);

}  // namespace parallax::telemetry::dds
