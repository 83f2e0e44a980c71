#include "firmware/control/robot_configs.hpp"

namespace parallax::control {

KinematicLimits kinematic_limits(const config::RobotParams& robot) {
  KinematicLimits l;
  l.wheel_radius_m = robot.chassis.wheel_radius_m;
  l.track_width_m = robot.chassis.track_width_m;
  l.max_v_m_s = robot.limits.max_linear_m_s;
  l.max_omega_rad_s = robot.limits.max_angular_rad_s;
  l.max_accel_m_s2 = robot.limits.max_linear_accel_m_s2;
  l.max_alpha_rad_s2 = robot.limits.max_angular_accel_rad_s2;
  l.max_wheel_rad_s = robot.limits.max_wheel_rad_s;
  return l;
}

OdometryGeometry odometry_geometry(const config::RobotParams& robot) {
  OdometryGeometry g;
  g.wheel_radius_m = robot.chassis.wheel_radius_m;
  g.track_width_m = robot.chassis.track_width_m;
  g.ticks_per_rev = robot.chassis.encoder_ticks_per_rev;
  return g;
}

ShieldConfig with_robot(ShieldConfig c, const config::RobotParams& robot) {
  c.footprint_radius_m = robot.chassis.footprint_radius_m;
  c.accel_m_s2 = robot.limits.max_linear_accel_m_s2;
  return c;
}

SectorMemoryConfig with_robot(SectorMemoryConfig c, const config::RobotParams& robot) {
  c.image_width_px = robot.camera.width_px;
  c.hfov_rad = robot.camera.hfov_rad;
  c.mount_forward_m = robot.camera.mount_forward_m;
  return c;
}

StateConfig with_robot(StateConfig c, const config::RobotParams& robot) {
  c.image_width_px = robot.camera.width_px;
  return c;
}

ActionConfig with_robot(ActionConfig c, const config::RobotParams& robot) {
  c.v_base_m_s = robot.limits.max_linear_m_s;
  return c;
}

}  // namespace parallax::control
