// The paper's reward (Nguyen et al., §2.1.2), one implementation shared by the training
// environment and the firmware (which may log it), so the two cannot drift apart.
//
// Per decision step, with d the goal distance after the step, D the goal distance at the
// start of the episode and γ the heading error after the step (bearing to goal − yaw):
//
//   heading factor  h(γ) = 1 − 2·|γ|/π              in [−1, 1]; +1 facing the goal,
//                                                    0 at ±90°, −1 facing away
//   progress gate   g(d) = 2^(d/D)                   2 at the start, 1 at the goal
//   step reward     r    = heading_gain · h(γ) · g(d)
//   collision       r    = collision_reward (−100), episode ends
//   goal reached    r    = goal_reward (+300), episode ends (d ≤ goal_radius_m)
//
// Reading of the paper: its reward is the TurtleBot3-style "heading reward times 2^(d/D)"
// (the same five actions ω ∈ {0, ±0.75, ±1.5} rad/s); the paper's pseudo-code writes 100
// for a collision, its text −100: −100 is used. The triangular h(γ) is the closed form of
// TurtleBot3's yaw reward. heading_gain = 5 as there. A collision wins over the goal when a
// step does both (the robot touched something).
#pragma once

#include <cstdint>

namespace parallax::control {

struct RewardConfig {
  double heading_gain = 5.0;
  double collision_reward = -100.0;
  double goal_reward = 300.0;
  double goal_radius_m = 0.25;
};

enum class StepOutcome : std::uint8_t { kRunning, kCollision, kGoal };

struct RewardInput {
  double goal_distance_m = 0.0;          // after the step
  double initial_goal_distance_m = 1.0;  // D: at the start of the episode (> 0)
  double heading_error_rad = 0.0;        // after the step, in (−π, π]
  bool collided = false;
};

struct RewardResult {
  double reward = 0.0;
  StepOutcome outcome = StepOutcome::kRunning;
};

// h(γ) above; non-finite input reads as facing away (−1).
double heading_factor(double heading_error_rad);

// 2^(d/D); D ≤ 0 or non-finite inputs are treated as d/D = 1.
double progress_gate(double goal_distance_m, double initial_goal_distance_m);

RewardResult step_reward(const RewardInput& in, const RewardConfig& c);

}  // namespace parallax::control
