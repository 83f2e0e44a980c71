// Filling the generated ROS 2 structs from plain samples (no network).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "firmware/control/actions.hpp"
#include "firmware/control/state_builder.hpp"
#include "firmware/perception/detections.hpp"
#include "firmware/telemetry/dds/detections_message.hpp"
#include "firmware/telemetry/dds/diagnostics_message.hpp"
#include "firmware/telemetry/dds/ros_messages.hpp"

namespace parallax::telemetry::dds {
namespace {

// parallax_msgs/Decision.msg fixes float32[7] state and float32[5] q_values: the firmware's
// policy shape must stay that, and the detections capacity must cover the detector's.
static_assert(kDecisionStateSize == control::kStateSize);
static_assert(kDecisionActions == control::kActions);
static_assert(kMaxPublishedDetections >= perception::kMaxDetections);

TEST(RosMessages, DecisionCarriesStateQValuesActionAndVelocity) {
  DecisionSample s;
  s.stamp_ns = 2'500'000'000;
  s.decision_index = 42;
  s.state = {0.1F, 0.2F, 0.3F, 0.4F, 0.5F, 0.6F, -0.7F};
  s.q_values = {1.0F, 2.0F, 3.0F, 4.0F, 5.0F};
  s.action = 4;
  s.v_m_s = 0.35;
  s.w_rad_s = -1.5;
  parallax_msgs_msg_dds__Decision_ m{};
  fill_decision(s, m);
  EXPECT_EQ(m.header.stamp.sec, 2);
  EXPECT_EQ(m.header.stamp.nanosec, 500'000'000U);
  EXPECT_STREQ(m.header.frame_id, "base_link");
  EXPECT_EQ(m.decision_index, 42U);
  EXPECT_FLOAT_EQ(m.state[6], -0.7F);
  EXPECT_FLOAT_EQ(m.q_values[4], 5.0F);
  EXPECT_EQ(m.action, 4);
  EXPECT_DOUBLE_EQ(m.linear_velocity, 0.35);
  EXPECT_DOUBLE_EQ(m.angular_velocity, -1.5);
}

TEST(RosMessages, OdometryYawBecomesAUnitZQuaternion) {
  OdomSample s;
  s.yaw_rad = 2.0;
  nav_msgs_msg_dds__Odometry_ m{};
  fill_odometry(s, m);
  const auto& q = m.pose.pose.orientation;
  EXPECT_DOUBLE_EQ(q.x, 0.0);
  EXPECT_DOUBLE_EQ(q.y, 0.0);
  EXPECT_NEAR(q.z * q.z + q.w * q.w, 1.0, 1e-15);
  EXPECT_NEAR(2.0 * std::atan2(q.z, q.w), 2.0, 1e-12);
}

TEST(DetectionsMessage, OneHypothesisPerBoxWithCentreSizeAndDepth) {
  DetectionsSample s;
  s.stamp_ns = 7;
  s.count = 2;
  s.items[0] = DetectionSample{10.0F, 20.0F, 30.0F, 60.0F, 0.9F, 0, true, 2.0, 0.5, 0.1};
  s.items[1] = DetectionSample{0.0F, 0.0F, 4.0F, 4.0F, 0.3F, 2, false, 0, 0, 0};
  DetectionsMessage msg;
  const auto& m = msg.fill(s);
  ASSERT_EQ(m.detections._length, 2U);
  const auto& d0 = m.detections._buffer[0];
  EXPECT_DOUBLE_EQ(d0.bbox.center.position.x, 20.0);
  EXPECT_DOUBLE_EQ(d0.bbox.center.position.y, 40.0);
  EXPECT_DOUBLE_EQ(d0.bbox.size_x, 20.0);
  EXPECT_DOUBLE_EQ(d0.bbox.size_y, 40.0);
  ASSERT_EQ(d0.results._length, 1U);
  EXPECT_STREQ(d0.results._buffer[0].hypothesis.class_id, "person");
  EXPECT_NEAR(d0.results._buffer[0].hypothesis.score, 0.9, 1e-6);
  EXPECT_DOUBLE_EQ(d0.results._buffer[0].pose.pose.position.x, 2.0);
  const auto& d1 = m.detections._buffer[1];
  EXPECT_STREQ(d1.results._buffer[0].hypothesis.class_id, "pillar");
  EXPECT_DOUBLE_EQ(d1.results._buffer[0].pose.covariance[0], -1.0);  // no depth
  // More than the capacity is clipped, never overflows.
  s.count = 1000;
  EXPECT_EQ(msg.fill(s).detections._length, kMaxPublishedDetections);
}

std::map<std::string, std::string> values_of(const diagnostic_msgs_msg_dds__DiagnosticStatus_& st) {
  std::map<std::string, std::string> kv;
  for (std::uint32_t i = 0; i < st.values._length; ++i) {
    kv[st.values._buffer[i].key] = st.values._buffer[i].value;
  }
  return kv;
}

TEST(DiagnosticsMessage, ReportsSupervisorTimingCanAndRejectedInputs) {
  DiagnosticsSample s;
  s.supervisor_state = "DEGRADED";
  s.last_cause = "camera_stale";
  s.supervisor_level = DiagLevel::kWarn;
  s.control_deadline_misses = 3;
  s.frames_dropped = 5;
  s.e2e_crc_errors = 2;
  s.stages[0] = StageLatency{"detector", 1234.5, 2000.0, 3100.25};
  s.stage_count = 1;
  CommandStats c;
  c.rejected.count(InputReject::kOutsideArena);
  c.rejected.count(InputReject::kOutsideArena);
  c.goals_accepted = 1;
  DiagnosticsMessage msg;
  const auto& m = msg.fill(s, c);
  ASSERT_EQ(m.status._length, kDiagStatuses);
  const auto& sup = m.status._buffer[0];
  EXPECT_STREQ(sup.name, "parallax: safety supervisor");
  EXPECT_EQ(sup.level, 1);
  EXPECT_STREQ(sup.message, "DEGRADED");
  EXPECT_EQ(values_of(sup)["last_cause"], "camera_stale");
  const auto timing = values_of(m.status._buffer[1]);
  EXPECT_EQ(timing.at("control_deadline_misses"), "3");
  EXPECT_EQ(timing.at("detector_mean_us"), "1234.5");
  EXPECT_EQ(timing.at("detector_max_us"), "3100.2");
  EXPECT_EQ(m.status._buffer[1].level, 1);  // misses since start: WARN
  EXPECT_EQ(values_of(m.status._buffer[2]).at("frames_dropped"), "5");
  EXPECT_EQ(values_of(m.status._buffer[3]).at("e2e_crc_errors"), "2");
  const auto cmd = values_of(m.status._buffer[4]);
  EXPECT_EQ(cmd.at("rejected_outside_arena"), "2");
  EXPECT_EQ(cmd.at("rejected_stale"), "0");
  EXPECT_EQ(cmd.at("goals_accepted"), "1");
  EXPECT_EQ(m.status._buffer[4].level, 1);
}

TEST(DiagnosticsMessage, LongNamesAreTruncatedNotOverflowed) {
  DiagnosticsSample s;
  const std::string longname(500, 'x');
  s.supervisor_state = longname.c_str();
  s.stages[0].name = longname.c_str();
  s.stage_count = 100;  // more than kMaxStages: clipped
  DiagnosticsMessage msg;
  const auto& m = msg.fill(s, CommandStats{});
  EXPECT_EQ(std::string(m.status._buffer[0].message).size(), kDiagValueChars - 1);
  EXPECT_LE(m.status._buffer[1].values._length, kDiagMaxValues);
  for (std::uint32_t i = 0; i < m.status._buffer[1].values._length; ++i) {
    EXPECT_LT(std::string(m.status._buffer[1].values._buffer[i].key).size(), kDiagKeyChars);
  }
}

}  // namespace
}  // namespace parallax::telemetry::dds
