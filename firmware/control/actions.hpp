// The policy's five discrete actions → body velocity (paper Eq. 6–7).
//
//   Eq. 6  ω_a = angular_rad_s[a],   a = 0..4  →  {+1.5, +0.75, 0, −0.75, −1.5} rad/s
//          (index 0 turns hardest left/CCW, index 4 hardest right; TurtleBot3 order)
//   Eq. 7  v_a = v_base · clamp(h(γ − ω_a·Δt), min_speed_fraction, 1)
//
// i.e. v = v_base · (the heading factor of the reward, reward.hpp) predicted for the
// heading error the action leads to after one decision period Δt: full speed when the
// action points the robot at the goal, slow when it turns it away. The floor
// (min_speed_fraction, our choice: 0.2) keeps the robot creeping forward so a turn away
// from the goal around an obstacle still makes progress; the paper gives no floor.
#pragma once

#include <array>
#include <cstddef>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/diff_drive_kinematics.hpp"

namespace parallax::control {

inline constexpr std::size_t kActions = 5;

struct ActionConfig {
  std::array<double, kActions> angular_rad_s{1.5, 0.75, 0.0, -0.75, -1.5};
  // Eq. 7's v_base: the robot's top speed (with_robot(ActionConfig, robot) sets it). The
  // policy file records it, so a policy trained for another speed is refused at init.
  double v_base_m_s = config::kDefaultRobot.limits.max_linear_m_s;
  double min_speed_fraction = 0.2;  // floor of the Eq. 7 speed factor
  double decision_period_s = 0.1;   // Δt, 10 Hz decisions
};

// Out-of-range indices map to the straight action (index 2); a non-finite heading error
// gives the floor speed.
BodyVelocity action_velocity(std::size_t action, double heading_error_rad, const ActionConfig& c);

}  // namespace parallax::control
