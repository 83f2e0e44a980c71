#include "firmware/control/reward.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "firmware/control/odometry.hpp"

namespace parallax::control {

double heading_factor(double heading_error_rad) {
  if (!std::isfinite(heading_error_rad)) return -1.0;
  const double g = std::fabs(wrap_angle_rad(heading_error_rad));
  return std::clamp(1.0 - 2.0 * g / std::numbers::pi, -1.0, 1.0);
}

double progress_gate(double goal_distance_m, double initial_goal_distance_m) {
  double ratio = 1.0;
  if (std::isfinite(goal_distance_m) && std::isfinite(initial_goal_distance_m) &&
      initial_goal_distance_m > 0.0) {
    ratio = std::clamp(goal_distance_m / initial_goal_distance_m, 0.0, 4.0);
  }
  return std::exp2(ratio);
}

RewardResult step_reward(const RewardInput& in, const RewardConfig& c) {
  if (in.collided) return {c.collision_reward, StepOutcome::kCollision};
  if (std::isfinite(in.goal_distance_m) && in.goal_distance_m <= c.goal_radius_m)
    return {c.goal_reward, StepOutcome::kGoal};
  const double r = c.heading_gain * heading_factor(in.heading_error_rad) *
                   progress_gate(in.goal_distance_m, in.initial_goal_distance_m);
  return {r, StepOutcome::kRunning};
}

}  // namespace parallax::control
