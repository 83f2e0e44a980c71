#include "tools/dqn/kinematic_plant.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::dqn {

control::KinematicLimits limits_from(const config::RobotParams& p) {
  control::KinematicLimits l;
  l.wheel_radius_m = p.chassis.wheel_radius_m;
  l.track_width_m = p.chassis.track_width_m;
  l.max_v_m_s = p.limits.max_linear_m_s;
  l.max_omega_rad_s = p.limits.max_angular_rad_s;
  l.max_accel_m_s2 = p.limits.max_linear_accel_m_s2;
  l.max_alpha_rad_s2 = p.limits.max_angular_accel_rad_s2;
  l.max_wheel_rad_s = p.limits.max_wheel_rad_s;
  return l;
}

void KinematicPlant::reset(const control::Pose2& pose) {
  pose_ = pose;
  vel_ = {};
}

KinematicStep KinematicPlant::step(const control::BodyVelocity& target, int substeps, double dt_s) {
  KinematicStep out;
  const int n = std::clamp(substeps, 1, 16);
  const control::BodyVelocity goal = control::clamp_velocity(target, lim_);
  out.waypoints[0] = pose_;
  const double half_track = 0.5 * lim_.track_width_m;
  for (int i = 0; i < n; ++i) {
    vel_ = control::ramp_velocity(vel_, goal, lim_, dt_s);
    const double ds = vel_.v_m_s * dt_s;
    const double dth = vel_.omega_rad_s * dt_s;
    pose_ = control::integrate_arc(pose_, ds - dth * half_track, ds + dth * half_track,
                                   lim_.track_width_m);
    out.distance_m += std::fabs(ds);
    out.waypoints[static_cast<std::size_t>(i + 1)] = pose_;
  }
  out.count = n + 1;
  return out;
}

}  // namespace parallax::dqn
