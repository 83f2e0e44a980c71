// parallax-fw's pure pieces: the components' configurations from the parameters, the task
// specs, and the outcome (and exit status) from how the run ended.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "firmware/config/robot_params.hpp"
#include "firmware/main/fw_config.hpp"
#include "firmware/main/fw_outcome.hpp"
#include "firmware/main/fw_report.hpp"

namespace parallax::fw {
namespace {

Options parsed(std::vector<std::string> args) {
  args.insert(args.begin(), {"parallax-fw", "--start", "0.5", "1.5", "0.7", "--goal", "5", "4"});
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  Options o;
  std::string err;
  EXPECT_EQ(parse_options(static_cast<int>(argv.size()), argv.data(), o, err), ParseResult::kOk)
      << err;
  return o;
}

TEST(FwConfig, TheDeployedProfileRunsTheDeployedShield) {
  const control::ShieldConfig s = shield_config(parsed({}), config::kDefaultRobot);
  constexpr control::ShieldConfig d = control::deployed_shield_config();
  EXPECT_EQ(s.margin_m, d.margin_m);
  EXPECT_EQ(s.avoid_unseen, d.avoid_unseen);
  EXPECT_EQ(s.turn_in_place_when_blocked, d.turn_in_place_when_blocked);
  EXPECT_EQ(s.keep_turn_direction_when_blocked, d.keep_turn_direction_when_blocked);
  EXPECT_EQ(s.stop_when_blocked, d.stop_when_blocked);
  EXPECT_EQ(s.contact_only_when_closer, d.contact_only_when_closer);
  EXPECT_EQ(s.memory_keep_within_m, d.memory_keep_within_m);
  EXPECT_EQ(s.memory_body_depth_m, d.memory_body_depth_m);
  EXPECT_EQ(s.horizon_s, d.horizon_s);
  EXPECT_EQ(s.speed_levels, d.speed_levels);
  EXPECT_EQ(s.footprint_radius_m, config::kDefaultRobot.chassis.footprint_radius_m);
}

TEST(FwConfig, TheShieldTakesTheRobotsFootprint) {
  config::RobotParams big = config::kDefaultRobot;
  big.chassis.footprint_radius_m = 0.35;
  const Options o = parsed({});
  EXPECT_EQ(shield_config(o, big).footprint_radius_m, 0.35);
  EXPECT_EQ(perception_config(o, big, {true, true}).shield.footprint_radius_m, 0.35);
  EXPECT_EQ(shield_config(o, big).margin_m, control::deployed_shield_config().margin_m);
}

TEST(FwConfig, ThePaperProfileRunsTheBareShieldAtEq7SpeedOnObjectDepth) {
  const Options o = parsed({"--profile", "paper"});
  const control::ShieldConfig s = shield_config(o, config::kDefaultRobot);
  constexpr control::ShieldConfig bare{};
  EXPECT_EQ(s.margin_m, bare.margin_m);
  EXPECT_EQ(s.avoid_unseen, bare.avoid_unseen);
  EXPECT_EQ(s.turn_in_place_when_blocked, bare.turn_in_place_when_blocked);
  EXPECT_EQ(s.keep_turn_direction_when_blocked, bare.keep_turn_direction_when_blocked);
  EXPECT_EQ(s.stop_when_blocked, bare.stop_when_blocked);
  EXPECT_EQ(s.contact_only_when_closer, bare.contact_only_when_closer);
  EXPECT_EQ(s.memory_keep_within_m, bare.memory_keep_within_m);
  EXPECT_EQ(s.memory_body_depth_m, bare.memory_body_depth_m);
  const app::PerceptionConfig pc = perception_config(o, config::kDefaultRobot, {true, true});
  EXPECT_FALSE(pc.shield_governor);
  EXPECT_EQ(pc.depth_mode, perception::DepthMode::kObjectsOnly);
  EXPECT_TRUE(pc.use_shield);  // the policy file's flag, not the profile's
  const app::PerceptionConfig dc =
      perception_config(parsed({}), config::kDefaultRobot, {true, true});
  EXPECT_TRUE(dc.shield_governor);
  EXPECT_EQ(dc.depth_mode, perception::DepthMode::kFused);
}

TEST(FwConfig, MemoryFollowsThePolicyUnlessForced) {
  EXPECT_TRUE(perception_config(parsed({}), config::kDefaultRobot, {true, false}).use_memory);
  EXPECT_FALSE(perception_config(parsed({}), config::kDefaultRobot, {false, false}).use_memory);
  EXPECT_FALSE(perception_config(parsed({"--memory", "off"}), config::kDefaultRobot, {true, false})
                   .use_memory);
  EXPECT_TRUE(perception_config(parsed({"--memory", "on"}), config::kDefaultRobot, {false, false})
                  .use_memory);
  EXPECT_FALSE(perception_config(parsed({}), config::kDefaultRobot, {true, false}).use_shield);
}

TEST(FwConfig, PosesTimeoutsAndPeriodsReachTheComponents) {
  const Options o =
      parsed({"--clock-timeout-ms", "250", "--attach-timeout-s", "1.5", "--feedback-timeout-ms",
              "200", "--goal-radius-m", "0.4", "--can", "udp:z"});
  const hal::BoardConfig b = board_config(o);
  EXPECT_EQ(b.can, "udp:z");
  EXPECT_EQ(b.clock_stall_timeout_ns, 250 * hal::kNsPerMs);
  EXPECT_EQ(b.attach_timeout_ns, 1500 * hal::kNsPerMs);
  EXPECT_EQ(safety_config(o).feedback_timeout_ns, 200 * hal::kNsPerMs);
  const app::ControlConfig cc = control_config(o, config::kDefaultRobot);
  EXPECT_DOUBLE_EQ(cc.start.x_m, 0.5);
  EXPECT_DOUBLE_EQ(cc.start.y_m, 1.5);
  EXPECT_DOUBLE_EQ(cc.start.yaw_rad, 0.7);
  EXPECT_DOUBLE_EQ(cc.goal_x_m, 5.0);
  EXPECT_DOUBLE_EQ(cc.goal_radius_m, 0.4);
  EXPECT_EQ(cc.period_ns, 10 * hal::kNsPerMs);  // 100 Hz control
  EXPECT_FALSE(cc.hold_until_reset);
  EXPECT_TRUE(
      control_config(parsed({"--hold-until-reset"}), config::kDefaultRobot).hold_until_reset);
  const app::PerceptionConfig pc = perception_config(o, config::kDefaultRobot, {true, true});
  EXPECT_EQ(pc.camera_period_ns, 100 * hal::kNsPerMs);  // 10 Hz camera
  EXPECT_DOUBLE_EQ(pc.goal_y_m, 4.0);
}

TEST(FwConfig, DefaultTimeoutsAreTheComponentsOwn) {
  const Options o = parsed({});
  EXPECT_EQ(board_config(o).clock_stall_timeout_ns, hal::BoardConfig{}.clock_stall_timeout_ns);
  EXPECT_EQ(board_config(o).attach_timeout_ns, hal::BoardConfig{}.attach_timeout_ns);
  EXPECT_EQ(safety_config(o).feedback_timeout_ns, exec::SafetyConfig{}.feedback_timeout_ns);
}

TEST(FwConfig, LockstepKeepsTheGridRealTimeWakesOnInputs) {
  hal::Event ready;
  const TaskSpecs l = task_specs(config::kDefaultRobot, true, &ready);
  EXPECT_FALSE(l.perception.input_driven);
  EXPECT_EQ(l.control.wake_event, nullptr);
  EXPECT_EQ(l.perception.offset_ns, hal::kNsPerMs);
  const TaskSpecs r = task_specs(config::kDefaultRobot, false, &ready);
  EXPECT_TRUE(r.perception.input_driven);
  EXPECT_EQ(r.control.wake_event, &ready);
}

// ---- outcome ----

RunEnd ended(exec::StopReason reason, hal::ClockLoss loss, exec::SafetyState state,
             app::MissionEnd end, bool goal = false) {
  RunEnd e;
  e.reason = reason;
  e.loss = loss;
  e.final_state = state;
  e.mission_end = end;
  e.goal_reached = goal;
  return e;
}

using app::MissionEnd;
using exec::SafetyState;
using exec::StopReason;
using hal::ClockLoss;

TEST(FwOutcome, GoalTimeLimitAndAnOrderlySimulatorEndExitZero) {
  Outcome o = classify(ended(StopReason::kStopRequested, ClockLoss::kNone, SafetyState::kRun,
                             MissionEnd::kGoalReached));
  EXPECT_EQ(o.outcome, "goal_reached");
  EXPECT_EQ(o.exit_code, kExitOk);
  o = classify(ended(StopReason::kStopRequested, ClockLoss::kNone, SafetyState::kRun,
                     MissionEnd::kTimeLimit));
  EXPECT_EQ(o.outcome, "time_limit");
  EXPECT_EQ(o.exit_code, kExitOk);
  o = classify(ended(StopReason::kClockStopped, ClockLoss::kShutdown, SafetyState::kRun,
                     MissionEnd::kRunning));
  EXPECT_EQ(o.outcome, "sim_ended");
  EXPECT_EQ(o.exit_code, kExitOk);
  o = classify(ended(StopReason::kClockStopped, ClockLoss::kShutdown, SafetyState::kRun,
                     MissionEnd::kRunning, true));
  EXPECT_EQ(o.outcome, "goal_reached");  // reached, and the simulator stopped at the goal
}

TEST(FwOutcome, ALostClockASafetyStopAndASignalExitOne) {
  Outcome o = classify(ended(StopReason::kClockStopped, ClockLoss::kSourceGone,
                             SafetyState::kSafeStop, MissionEnd::kGoalReached));
  EXPECT_EQ(o.outcome, "clock_lost");  // before everything else, even a goal
  EXPECT_EQ(o.exit_code, kExitStopped);
  EXPECT_NE(o.message.find(hal::to_string(ClockLoss::kSourceGone)), std::string::npos);
  o = classify(ended(StopReason::kStopRequested, ClockLoss::kNone, SafetyState::kSafeStop,
                     MissionEnd::kRunning));
  EXPECT_EQ(o.outcome, "safe_stop");
  EXPECT_EQ(o.exit_code, kExitStopped);
  o = classify(ended(StopReason::kStopRequested, ClockLoss::kNone, SafetyState::kFault,
                     MissionEnd::kTimeLimit));
  EXPECT_EQ(o.outcome, "fault");
  EXPECT_EQ(o.exit_code, kExitStopped);
  o = classify(
      ended(StopReason::kStopRequested, ClockLoss::kNone, SafetyState::kRun, MissionEnd::kRunning));
  EXPECT_EQ(o.outcome, "interrupted");
  EXPECT_EQ(o.exit_code, kExitStopped);
}

TEST(FwOutcome, AGoalReachedThenSafetyStoppedIsStillTheGoal) {
  const Outcome o = classify(ended(StopReason::kStopRequested, ClockLoss::kNone,
                                   SafetyState::kSafeStop, MissionEnd::kGoalReached));
  EXPECT_EQ(o.outcome, "goal_reached");
  EXPECT_EQ(o.exit_code, kExitStopped);  // the stop still counts for the exit status
}

// The report echoes every parameter's effective value, from the same table.
TEST(FwReport, EchoesTheParametersBesideTheRunFacts) {
  RunFacts f;
  f.outcome = "goal_reached";
  f.parameters_json = parameters_json(parsed({"--profile", "paper", "--duration-s", "33"}));
  const std::string r = report_json(f, RunParts{});
  EXPECT_NE(r.find("\"config\":{"), std::string::npos) << r;
  EXPECT_NE(r.find("\"parameters\":{\"profile\":\"paper\""), std::string::npos) << r;
  EXPECT_NE(r.find("\"duration-s\":33"), std::string::npos) << r;
  EXPECT_NE(r.find("\"shield-margin-m\":0.03"), std::string::npos) << r;
}

}  // namespace
}  // namespace parallax::fw
