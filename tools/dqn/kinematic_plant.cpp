#include "tools/dqn/kinematic_plant.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::dqn {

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
