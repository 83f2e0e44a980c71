// What the independent ROS 2-style test participants (ros2_participant.cpp in the HIL
// tests, the ros2_peer process) share: ROS 2's default QoS and a monotonic clock in seconds.
#pragma once

#include <dds/dds.h>

#include <ctime>

namespace parallax::test {

// ROS 2's default QoS (rmw_qos_profile_default): reliable, keep last 10, volatile. The
// caller deletes it (dds_delete_qos).
inline dds_qos_t* ros_default_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  return q;
}

inline double mono_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace parallax::test
