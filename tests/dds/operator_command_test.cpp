// What the DDS side hands the control task (app::OperatorCommand through a DoubleBuffer):
// a new goal re-arms a mission that reached its goal and is passed on to perception with the
// pose; an e-stop engage latches the supervisor's e-stop like an ESTOP frame; a repeated
// command changes nothing. And the DdsSink itself: over loopback DDS, a valid goal and an
// engage reach the buffer, a NaN goal does not and is counted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "firmware/telemetry/dds/dds_sink.hpp"
#include "firmware/telemetry/dds/dds_writer.hpp"
#include "firmware/telemetry/dds/ros_conventions.hpp"
#include "firmware/telemetry/dds/ros_messages.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "std_msgs/msg/Bool.h"
#include "tests/unit/app/control_rig.hpp"

namespace parallax::test {
namespace {

TEST(OperatorCommand, NewGoalRearmsAMissionThatReachedItsGoal) {
  app::ControlConfig c = ControlRig::config();
  c.start = {c.goal_x_m - 0.1, c.goal_y_m, 0.0};  // inside the goal radius from the start
  ControlRig rig(c);
  exec::DoubleBuffer<app::OperatorCommand> commands;
  rig.task_.set_operator_commands(&commands);
  rig.ticks_per_cycle_ = 0;  // standing still
  for (int i = 0; i < 30; ++i)
    rig.cycle();
  ASSERT_TRUE(rig.task_.goal_reached());
  ASSERT_EQ(rig.sup_.state(), exec::SafetyState::kReady);
  ASSERT_FALSE(rig.last_command().enable);

  commands.write(app::OperatorCommand{1, 1.5, 0.5, 0});
  for (int i = 0; i < 5; ++i)
    rig.cycle();
  EXPECT_FALSE(rig.task_.goal_reached());
  EXPECT_EQ(rig.task_.counters().operator_goals, 1U);
  EXPECT_EQ(rig.task_.goal_x_m(), 1.5);
  EXPECT_EQ(rig.sup_.state(), exec::SafetyState::kRun);
  EXPECT_TRUE(rig.last_command().enable);
  // Perception gets the new goal with the pose (one owner of the goal).
  app::PoseSample p;
  ASSERT_TRUE(rig.pose_.read(p));
  EXPECT_TRUE(p.has_goal);
  EXPECT_EQ(p.goal_x_m, 1.5);
  EXPECT_EQ(p.goal_y_m, 0.5);
  EXPECT_EQ(rig.host_.stop_requests, 0);
}

TEST(OperatorCommand, EstopEngageLatchesLikeAnEstopFrame) {
  ControlRig rig(ControlRig::config());
  exec::DoubleBuffer<app::OperatorCommand> commands;
  rig.task_.set_operator_commands(&commands);
  for (int i = 0; i < 30; ++i)
    rig.cycle();
  ASSERT_EQ(rig.sup_.state(), exec::SafetyState::kRun);
  commands.write(app::OperatorCommand{0, 0.0, 0.0, 1});
  rig.cycle();
  EXPECT_EQ(rig.sup_.state(), exec::SafetyState::kSafeStop);
  EXPECT_EQ(rig.sup_.last_cause(), exec::SafetyCause::kEstop);
  EXPECT_FALSE(rig.last_command().enable);
  // The same count again (a goal changed, no new engage) and a new goal: still stopped.
  commands.write(app::OperatorCommand{1, 2.0, 2.0, 1});
  for (int i = 0; i < 50; ++i)
    rig.cycle();
  EXPECT_EQ(rig.sup_.state(), exec::SafetyState::kSafeStop);
  EXPECT_EQ(rig.task_.counters().operator_estops, 1U);
  EXPECT_EQ(rig.task_.counters().operator_goals, 1U);
  EXPECT_FALSE(rig.last_command().enable);
}

TEST(OperatorCommand, NoCommandChannelMeansTheConfiguredGoal) {
  ControlRig rig(ControlRig::config());
  for (int i = 0; i < 30; ++i)
    rig.cycle();
  EXPECT_EQ(rig.task_.goal_x_m(), 5.0);
  EXPECT_EQ(rig.task_.counters().operator_goals, 0U);
  EXPECT_EQ(rig.sup_.state(), exec::SafetyState::kRun);
}

// ---- DdsSink::poll over loopback DDS -----------------------------------------------------

namespace td = telemetry::dds;

class SettableClock final : public hal::Clock {
 public:
  [[nodiscard]] hal::TimeNs now_ns() const override { return now; }
  bool sleep_until_ns(hal::TimeNs /*deadline_ns*/) override { return true; }
  hal::TimeNs now = 50 * hal::kNsPerS;
};

unsigned domain_for_this_test() {
  return 10U + static_cast<unsigned>(getpid()) % 200U;
}

geometry_msgs_msg_dds__PoseStamped_ goal_at(double x, double y, hal::TimeNs stamp_ns) {
  geometry_msgs_msg_dds__PoseStamped_ g{};
  g.header.stamp = td::ros_stamp(stamp_ns);
  g.header.frame_id = td::wire_string(td::kWorldFrame);
  g.pose.position.x = x;
  g.pose.position.y = y;
  g.pose.orientation.w = 1.0;
  return g;
}

TEST(DdsSinkPoll, AcceptedGoalsAndEngagesReachTheControlChannelRejectedOnesDoNot) {
  SettableClock clock;
  exec::DoubleBuffer<app::OperatorCommand> commands;
  td::DdsSinkConfig cfg;
  cfg.telemetry.dds.domain_id = domain_for_this_test();
  cfg.telemetry.dds.cyclonedds_config = PARALLAX_DDS_LOOPBACK_XML;
  td::DdsSink sink(cfg, clock, commands);
  ASSERT_TRUE(sink.ok());
  // A second participant in this process (same domain) as the sender.
  const dds_entity_t pp = dds_create_participant(cfg.telemetry.dds.domain_id, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  {
    td::DdsWriter goals(pp, &geometry_msgs_msg_dds__PoseStamped__desc, td::kTopicGoalPose);
    td::DdsWriter estops(pp, &std_msgs_msg_dds__Bool__desc, td::kTopicEstop);
    for (int i = 0; i < 500 && (goals.matched() == 0 || estops.matched() == 0); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GT(goals.matched(), 0U);
    const auto nan_goal = goal_at(std::nan(""), 2.0, clock.now);
    const auto good_goal = goal_at(2.0, 3.0, clock.now);
    ASSERT_TRUE(goals.write(&nan_goal));
    ASSERT_TRUE(goals.write(&good_goal));
    std_msgs_msg_dds__Bool_ b{};
    b.data = true;
    ASSERT_TRUE(estops.write(&b));

    app::OperatorCommand got;
    for (int i = 0; i < 300 && (got.goal_sequence == 0 || got.estop_engages == 0); ++i) {
      sink.poll();
      (void)commands.read(got);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(got.goal_sequence, 1U);
    EXPECT_EQ(got.goal_x_m, 2.0);
    EXPECT_EQ(got.goal_y_m, 3.0);
    EXPECT_EQ(got.estop_engages, 1U);
    EXPECT_EQ(sink.dds().command_stats().rejected.get(td::InputReject::kNonFinite), 1U);
    EXPECT_EQ(sink.counters().goals_forwarded, 1U);
  }
  dds_delete(pp);
}

}  // namespace
}  // namespace parallax::test
