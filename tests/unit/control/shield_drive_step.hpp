// One step of the closed-loop shield tests' robot: the commanded speed reached within the
// shield's acceleration bound, then a unicycle step at the mean speed along the mid-step
// heading. Shared so that the memory shield's and the grid shield's closed-loop tests drive
// the same plant.
#pragma once

#include <algorithm>
#include <cmath>

#include "firmware/control/diff_drive_kinematics.hpp"
#include "firmware/control/odometry.hpp"

namespace parallax::control::test {

// Advances pose p and speed v_m_s by dt_s under command cmd, the speed ramped at most
// accel_m_s2.
inline void shield_drive_step(Pose2& p, double& v_m_s, const BodyVelocity& cmd, double accel_m_s2,
                              double dt_s) {
  const double v_next = std::clamp(cmd.v_m_s, v_m_s - accel_m_s2 * dt_s, v_m_s + accel_m_s2 * dt_s);
  const double vm = 0.5 * (v_m_s + v_next);
  p.x_m += vm * dt_s * std::cos(p.yaw_rad + 0.5 * cmd.omega_rad_s * dt_s);
  p.y_m += vm * dt_s * std::sin(p.yaw_rad + 0.5 * cmd.omega_rad_s * dt_s);
  p.yaw_rad += cmd.omega_rad_s * dt_s;
  v_m_s = v_next;
}

}  // namespace parallax::control::test
