// parallax-monitor's screen from known samples (no network).
#include "tools/monitor/monitor_view.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "firmware/telemetry/dds/diagnostics_message.hpp"
#include "firmware/telemetry/dds/ros_messages.hpp"

namespace parallax::monitor {
namespace {

namespace td = telemetry::dds;
constexpr Clock_ns kS = 1'000'000'000;

TEST(MonitorView, ShowsPoseDecisionAndSupervisorFromTheSamples) {
  MonitorState s;
  nav_msgs_msg_dds__Odometry_ o{};
  td::fill_odometry(td::OdomSample{0, 1.5, -2.25, std::numbers::pi / 2, 0.4, -0.3}, o);
  s.on_odom(o, 10 * kS);
  td::DecisionSample d;
  d.decision_index = 77;
  d.action = 1;
  d.q_values = {0.5F, 9.25F, 1.0F, 2.0F, 3.0F};
  parallax_msgs_msg_dds__Decision_ dm{};
  td::fill_decision(d, dm);
  s.on_decision(dm, 10 * kS);
  td::DiagnosticsSample ds;
  ds.supervisor_state = "DEGRADED";
  ds.last_cause = "camera_stale";
  td::DiagnosticsMessage msg;
  s.on_diagnostics(msg.fill(ds, td::CommandStats{}), 10 * kS);

  ViewOptions v;
  v.colour = false;
  const std::string screen = render(s, 10 * kS + kS / 2, v);
  EXPECT_NE(screen.find("supervisor DEGRADED   last cause camera_stale"), std::string::npos)
      << screen;
  EXPECT_NE(screen.find("x   1.500 m  y  -2.250 m  yaw    90.0 deg"), std::string::npos) << screen;
  EXPECT_NE(screen.find("#77  action 1 (left)"), std::string::npos) << screen;
  EXPECT_NE(screen.find("*   9.250"), std::string::npos) << screen;  // the chosen Q-value
  EXPECT_NE(screen.find("1 msgs, 0.5 s ago"), std::string::npos) << screen;
  EXPECT_NE(screen.find("cmd_vel  v  0.000 m/s  w  0.000 rad/s   [no data]"), std::string::npos)
      << screen;
}

TEST(MonitorView, MarksDataOlderThanTheStaleLimit) {
  MonitorState s;
  geometry_msgs_msg_dds__Twist_ t = td::make_twist(0.1, 0.2);
  s.on_cmd_vel(t, 0);
  ViewOptions v;
  v.colour = false;
  v.stale_after_s = 2.0;
  EXPECT_EQ(render(s, 1 * kS, v).find("STALE"), std::string::npos);
  EXPECT_NE(render(s, 3 * kS, v).find("1 msgs, 3.0 s ago STALE"), std::string::npos);
}

}  // namespace
}  // namespace parallax::monitor
