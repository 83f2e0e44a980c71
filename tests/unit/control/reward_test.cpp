#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "firmware/control/reward.hpp"

namespace parallax::control {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Reward, HeadingFactorIsTriangular) {
  EXPECT_DOUBLE_EQ(heading_factor(0.0), 1.0);
  EXPECT_DOUBLE_EQ(heading_factor(kPi / 2), 0.0);
  EXPECT_DOUBLE_EQ(heading_factor(-kPi / 2), 0.0);
  EXPECT_DOUBLE_EQ(heading_factor(kPi), -1.0);
  EXPECT_NEAR(heading_factor(kPi / 4), 0.5, 1e-12);
  EXPECT_NEAR(heading_factor(2 * kPi + 0.1), heading_factor(0.1), 1e-12);  // wrapped
  EXPECT_DOUBLE_EQ(heading_factor(NAN), -1.0);
}

TEST(Reward, ProgressGateIsTwoToTheDistanceRatio) {
  EXPECT_DOUBLE_EQ(progress_gate(5.0, 5.0), 2.0);
  EXPECT_DOUBLE_EQ(progress_gate(0.0, 5.0), 1.0);
  EXPECT_NEAR(progress_gate(2.5, 5.0), std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(progress_gate(1.0, 0.0), 2.0);  // degenerate D → ratio 1
  EXPECT_DOUBLE_EQ(progress_gate(NAN, 5.0), 2.0);
}

TEST(Reward, StepRewardFacingGoalIsPositiveAwayNegative) {
  const RewardConfig c;
  const auto toward = step_reward({3.0, 6.0, 0.0, false}, c);
  EXPECT_EQ(toward.outcome, StepOutcome::kRunning);
  EXPECT_NEAR(toward.reward, 5.0 * std::exp2(0.5), 1e-12);
  const auto away = step_reward({3.0, 6.0, kPi, false}, c);
  EXPECT_NEAR(away.reward, -5.0 * std::exp2(0.5), 1e-12);
}

TEST(Reward, CollisionAndGoalAreTerminal) {
  const RewardConfig c;
  const auto hit = step_reward({0.1, 6.0, 0.0, true}, c);  // collision wins over goal
  EXPECT_EQ(hit.outcome, StepOutcome::kCollision);
  EXPECT_DOUBLE_EQ(hit.reward, -100.0);
  const auto goal = step_reward({0.24, 6.0, 2.0, false}, c);
  EXPECT_EQ(goal.outcome, StepOutcome::kGoal);
  EXPECT_DOUBLE_EQ(goal.reward, 300.0);
  EXPECT_EQ(step_reward({0.26, 6.0, 0.0, false}, c).outcome, StepOutcome::kRunning);
}

}  // namespace
}  // namespace parallax::control
