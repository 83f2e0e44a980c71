// Body velocity (v, ω) ↔ wheel speeds, with the robot's speed and acceleration limits.
// v is forward speed in m/s, ω yaw rate in rad/s (CCW positive); wheel speeds in rad/s,
// positive driving forward.
#pragma once

#include "firmware/config/robot_params.hpp"

namespace parallax::control {

struct BodyVelocity {
  double v_m_s = 0.0;
  double omega_rad_s = 0.0;
};

struct WheelSpeeds {
  double left_rad_s = 0.0;
  double right_rad_s = 0.0;
};

// The robot's wheels and limits (robot_params.hpp). The defaults are the default robot's;
// a consumer of another robot fills them with kinematic_limits(robot) (robot_configs.hpp).
struct KinematicLimits {
  double wheel_radius_m = config::kDefaultRobot.chassis.wheel_radius_m;
  double track_width_m = config::kDefaultRobot.chassis.track_width_m;
  double max_v_m_s = config::kDefaultRobot.limits.max_linear_m_s;
  double max_omega_rad_s = config::kDefaultRobot.limits.max_angular_rad_s;
  double max_accel_m_s2 = config::kDefaultRobot.limits.max_linear_accel_m_s2;
  double max_alpha_rad_s2 = config::kDefaultRobot.limits.max_angular_accel_rad_s2;
  double max_wheel_rad_s = config::kDefaultRobot.limits.max_wheel_rad_s;
};

WheelSpeeds to_wheels(const BodyVelocity& b, double wheel_radius_m, double track_width_m);
BodyVelocity to_body(const WheelSpeeds& w, double wheel_radius_m, double track_width_m);

// Clamps v and ω to their limits (non-finite input → zero), then scales both down together
// if a wheel would exceed max_wheel_rad_s, so the path curvature is kept.
BodyVelocity clamp_velocity(const BodyVelocity& b, const KinematicLimits& lim);

// Moves `current` toward `target` by at most the acceleration limits over dt_s.
BodyVelocity ramp_velocity(const BodyVelocity& current, const BodyVelocity& target,
                           const KinematicLimits& lim, double dt_s);

}  // namespace parallax::control
