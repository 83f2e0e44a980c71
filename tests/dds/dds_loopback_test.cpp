// DdsTelemetry against an independent ROS 2-style participant (ros2_peer, another process)
// over the loopback configuration: what one side writes, the other reads, with ROS 2's
// topic and type names and XCDR1 bytes. Every wait is bounded (discovery takes a moment).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "firmware/telemetry/dds/dds_telemetry.hpp"
#include "tests/dds/peer_process.hpp"

namespace parallax::telemetry::dds {
namespace {

using test::PeerProcess;

constexpr int kTimeoutS = 20;

hal::TimeNs realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec;
}

DdsTelemetryConfig loopback_config(unsigned domain) {
  DdsTelemetryConfig c;
  c.dds.domain_id = domain;
  c.dds.cyclonedds_config = PARALLAX_DDS_LOOPBACK_XML;
  c.goal.arena = ArenaBounds{0.0, 6.0, 0.0, 6.0, 0.2};
  return c;
}

PeerProcess start_peer(const char* mode, unsigned domain) {
  return PeerProcess({PARALLAX_DDS_PEER, mode, std::to_string(domain), PARALLAX_DDS_LOOPBACK_XML,
                      std::to_string(kTimeoutS)});
}

// Classic CDR (XCDR1), little-endian, written out by hand: what ROS 2 puts on the wire.
class Cdr {
 public:
  Cdr() { bytes_ = {0x00, 0x01, 0x00, 0x00}; }  // encapsulation CDR_LE, options 0
  void u32(std::uint32_t v) { raw(&v, 4); }
  void i32(std::int32_t v) { raw(&v, 4); }
  void f64(double v) { raw(&v, 8); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  [[nodiscard]] std::string hex() const {
    std::string h;
    char b[3];
    for (const auto c : bytes_) {
      std::snprintf(b, sizeof b, "%02x", c);
      h += b;
    }
    return h;
  }

 private:
  void raw(const void* p, std::size_t n) {
    while ((bytes_.size() - 4) % n != 0)
      bytes_.push_back(0);  // align to n in the payload
    const auto* c = static_cast<const std::uint8_t*>(p);
    bytes_.insert(bytes_.end(), c, c + n);
  }
  std::vector<std::uint8_t> bytes_;
};

TEST(DdsLoopback, CmdVelAndOdomReachAnIndependentRos2Participant) {
  const unsigned domain = test::test_domain_id();
  DdsTelemetry tel(loopback_config(domain));
  ASSERT_TRUE(tel.ok());
  PeerProcess peer = start_peer("recv-telemetry", domain);
  ASSERT_TRUE(peer.started());

  OdomSample o;
  o.stamp_ns = 1'700'000'000'123'456'789;
  o.x_m = 1.25;
  o.y_m = -2.5;
  o.yaw_rad = 0.5;
  o.v_m_s = 0.3;
  o.w_rad_s = -0.2;
  o.var_x_m2 = 0.01;

  // The peer subscribes at its own pace; samples written before it matched are not
  // delivered (volatile), so keep publishing until it has seen both topics.
  std::map<std::string, std::string> got;
  bool done = false;
  for (int i = 0; i < kTimeoutS * 50 && !done; ++i) {
    tel.publish_cmd_vel(o.stamp_ns, 0.25, -0.5);
    tel.publish_odom(o);
    while (auto line = peer.read_line(20)) {
      if (*line == "done" || *line == "timeout") {
        done = true;
        break;
      }
      const auto eq = line->find('=');
      if (eq != std::string::npos) got[line->substr(0, eq)] = line->substr(eq + 1);
    }
  }
  ASSERT_TRUE(done) << "peer never reported";
  EXPECT_EQ(peer.wait(5000), 0);

  EXPECT_EQ(got["twist_type"], "geometry_msgs::msg::dds_::Twist_");
  EXPECT_EQ(got["odom_type"], "nav_msgs::msg::dds_::Odometry_");
  EXPECT_DOUBLE_EQ(std::stod(got["twist_linear_x"]), 0.25);
  EXPECT_DOUBLE_EQ(std::stod(got["twist_linear_y"]), 0.0);
  EXPECT_DOUBLE_EQ(std::stod(got["twist_angular_z"]), -0.5);
  EXPECT_EQ(got["odom_frame_id"], "odom");
  EXPECT_EQ(got["odom_child_frame_id"], "base_link");
  EXPECT_EQ(got["odom_sec"], "1700000000");
  EXPECT_EQ(got["odom_nanosec"], "123456789");
  EXPECT_DOUBLE_EQ(std::stod(got["odom_x"]), 1.25);
  EXPECT_DOUBLE_EQ(std::stod(got["odom_y"]), -2.5);
  EXPECT_DOUBLE_EQ(std::stod(got["odom_qz"]), std::sin(0.25));
  EXPECT_DOUBLE_EQ(std::stod(got["odom_qw"]), std::cos(0.25));
  EXPECT_DOUBLE_EQ(std::stod(got["odom_v"]), 0.3);
  EXPECT_DOUBLE_EQ(std::stod(got["odom_w"]), -0.2);
  EXPECT_DOUBLE_EQ(std::stod(got["odom_var_x"]), 0.01);

  // Byte for byte what ROS 2 (rmw_cyclonedds_cpp) serialises for this nav_msgs/Odometry:
  // XCDR1, so 8-byte members are 8-aligned (XCDR2 would 4-align them).
  Cdr cdr;
  cdr.i32(1'700'000'000);
  cdr.u32(123'456'789);
  cdr.str("odom");
  cdr.str("base_link");
  for (double v : {1.25, -2.5, 0.0, 0.0, 0.0, std::sin(0.25), std::cos(0.25)})
    cdr.f64(v);
  for (int i = 0; i < 36; ++i)
    cdr.f64(i == 0 ? 0.01 : 0.0);
  for (double v : {0.3, 0.0, 0.0, 0.0, 0.0, -0.2})
    cdr.f64(v);
  for (int i = 0; i < 36; ++i)
    cdr.f64(0.0);
  EXPECT_EQ(got["odom_cdr"], cdr.hex());
}

TEST(DdsLoopback, GoalsAndEstopFromAnIndependentRos2ParticipantAreValidated) {
  const unsigned domain = test::test_domain_id();
  DdsTelemetry tel(loopback_config(domain));
  ASSERT_TRUE(tel.ok());
  PeerProcess peer = start_peer("send-commands", domain);
  ASSERT_TRUE(peer.started());

  // Both sides must have matched before the peer writes (volatile: nothing is replayed).
  std::optional<std::string> line = peer.read_line(kTimeoutS * 1000);
  ASSERT_EQ(line.value_or("<nothing>"), "matched");
  for (int i = 0;
       i < kTimeoutS * 100 && (tel.goal_publishers() == 0 || tel.estop_publishers() == 0); ++i) {
    struct timespec ts {
      0, 10'000'000
    };
    nanosleep(&ts, nullptr);
  }
  ASSERT_GE(tel.goal_publishers(), 1U);
  ASSERT_GE(tel.estop_publishers(), 1U);
  peer.write_line("go");
  ASSERT_EQ(peer.read_line(kTimeoutS * 1000).value_or("<nothing>"), "sent");

  std::vector<GoalCommand> goals;
  bool engaged = false;
  bool released = false;
  const CommandStats& st = tel.command_stats();
  for (int i = 0; i < kTimeoutS * 100; ++i) {
    GoalCommand g;
    if (tel.poll_goal(realtime_ns(), g)) goals.push_back(g);
    EstopCommand e;
    if (tel.poll_estop(e)) {
      engaged = engaged || e.engage;
      released = e.release;
    }
    if (st.goals_accepted + st.rejected.total() >= 8 && st.estops_accepted >= 2) break;
    struct timespec ts {
      0, 10'000'000
    };
    nanosleep(&ts, nullptr);
  }
  peer.write_line("done");
  EXPECT_EQ(peer.wait(5000), 0);

  EXPECT_EQ(st.goals_accepted, 2U);
  EXPECT_EQ(st.rejected.get(InputReject::kNonFinite), 1U);
  EXPECT_EQ(st.rejected.get(InputReject::kOutsideArena), 1U);
  EXPECT_EQ(st.rejected.get(InputReject::kWrongFrame), 1U);
  EXPECT_EQ(st.rejected.get(InputReject::kStale), 1U);
  EXPECT_EQ(st.rejected.get(InputReject::kFuture), 1U);
  EXPECT_EQ(st.rejected.get(InputReject::kBadStamp), 1U);
  EXPECT_EQ(st.rejected.total(), 6U);
  ASSERT_FALSE(goals.empty());
  // Only accepted goals come out, the newest last.
  EXPECT_DOUBLE_EQ(goals.back().x_m, 2.0);
  EXPECT_DOUBLE_EQ(goals.back().y_m, 2.5);
  for (const auto& g : goals) {
    EXPECT_TRUE((g.x_m == 3.0 && g.y_m == 4.0) || (g.x_m == 2.0 && g.y_m == 2.5));
  }
  EXPECT_EQ(st.estops_accepted, 2U);
  EXPECT_TRUE(engaged);
  EXPECT_TRUE(released);
}

TEST(DdsTelemetry, ABadConfigurationIsReportedAndEveryCallIsACountedNoOp) {
  DdsTelemetryConfig c = loopback_config(test::test_domain_id());
  c.dds.cyclonedds_config = "<CycloneDDS><Domain><General><NoSuchSetting/></General></Domain>";
  DdsTelemetry tel(c);
  EXPECT_FALSE(tel.ok());
  EXPECT_FALSE(tel.publish_cmd_vel(0, 0.1, 0.2));
  EXPECT_FALSE(tel.publish_odom(OdomSample{}));
  EXPECT_FALSE(tel.publish_diagnostics(DiagnosticsSample{}));
  EXPECT_EQ(tel.command_stats().write_failures, 3U);
  GoalCommand g;
  EXPECT_FALSE(tel.poll_goal(realtime_ns(), g));
  EstopCommand e;
  EXPECT_FALSE(tel.poll_estop(e));
  EXPECT_EQ(tel.goal_publishers(), 0U);
}

// parallax-monitor, as a user runs it: its screen shows what DdsTelemetry publishes, and its
// --goal and --estop commands arrive through poll_goal / poll_estop.
TEST(DdsLoopback, MonitorShowsTelemetryAndItsCommandsArrive) {
  const unsigned domain = test::test_domain_id();
  DdsTelemetry tel(loopback_config(domain));
  ASSERT_TRUE(tel.ok());
  const std::string d = std::to_string(domain);
  PeerProcess mon(
      {PARALLAX_MONITOR, "--domain", d, "--config", PARALLAX_DDS_LOOPBACK_XML, "--once", "3"});
  ASSERT_TRUE(mon.started());
  OdomSample o;
  o.x_m = 2.5;
  o.y_m = 3.75;
  DiagnosticsSample diag;
  diag.supervisor_state = "RUN";
  diag.last_cause = "start";
  std::string screen;
  for (int i = 0; i < kTimeoutS * 50; ++i) {
    tel.publish_odom(o);
    tel.publish_diagnostics(diag);
    while (auto line = mon.read_line(20))
      screen += *line + "\n";
    if (mon.eof()) break;
  }
  EXPECT_EQ(mon.wait(5000), 0);
  EXPECT_NE(screen.find("x   2.500 m  y   3.750 m"), std::string::npos) << screen;
  EXPECT_NE(screen.find("supervisor RUN   last cause start"), std::string::npos) << screen;

  PeerProcess goal({PARALLAX_MONITOR, "--domain", d, "--config", PARALLAX_DDS_LOOPBACK_XML,
                    "--goal", "1.5", "2.5"});
  PeerProcess estop(
      {PARALLAX_MONITOR, "--domain", d, "--config", PARALLAX_DDS_LOOPBACK_XML, "--estop"});
  GoalCommand g;
  bool got_goal = false;
  bool got_estop = false;
  for (int i = 0; i < kTimeoutS * 100 && !(got_goal && got_estop); ++i) {
    GoalCommand gi;
    if (tel.poll_goal(realtime_ns(), gi)) {
      g = gi;
      got_goal = true;
    }
    EstopCommand e;
    if (tel.poll_estop(e) && e.engage) got_estop = true;
    struct timespec ts {
      0, 10'000'000
    };
    nanosleep(&ts, nullptr);
  }
  EXPECT_EQ(goal.wait(10000), 0);
  EXPECT_EQ(estop.wait(10000), 0);
  ASSERT_TRUE(got_goal);
  EXPECT_DOUBLE_EQ(g.x_m, 1.5);
  EXPECT_DOUBLE_EQ(g.y_m, 2.5);
  EXPECT_TRUE(got_estop);
}

}  // namespace
}  // namespace parallax::telemetry::dds
