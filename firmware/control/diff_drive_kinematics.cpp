#include "firmware/control/diff_drive_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::control {

WheelSpeeds to_wheels(const BodyVelocity& b, double wheel_radius_m, double track_width_m) {
  const double half = 0.5 * track_width_m;
  return {(b.v_m_s - b.omega_rad_s * half) / wheel_radius_m,
          (b.v_m_s + b.omega_rad_s * half) / wheel_radius_m};
}

BodyVelocity to_body(const WheelSpeeds& w, double wheel_radius_m, double track_width_m) {
  return {0.5 * wheel_radius_m * (w.left_rad_s + w.right_rad_s),
          wheel_radius_m * (w.right_rad_s - w.left_rad_s) / track_width_m};
}

BodyVelocity clamp_velocity(const BodyVelocity& b, const KinematicLimits& lim) {
  BodyVelocity out{std::isfinite(b.v_m_s) ? b.v_m_s : 0.0,
                   std::isfinite(b.omega_rad_s) ? b.omega_rad_s : 0.0};
  out.v_m_s = std::clamp(out.v_m_s, -lim.max_v_m_s, lim.max_v_m_s);
  out.omega_rad_s = std::clamp(out.omega_rad_s, -lim.max_omega_rad_s, lim.max_omega_rad_s);
  const WheelSpeeds w = to_wheels(out, lim.wheel_radius_m, lim.track_width_m);
  const double peak = std::max(std::fabs(w.left_rad_s), std::fabs(w.right_rad_s));
  if (peak > lim.max_wheel_rad_s) {
    const double k = lim.max_wheel_rad_s / peak;
    out.v_m_s *= k;
    out.omega_rad_s *= k;
  }
  return out;
}

BodyVelocity ramp_velocity(const BodyVelocity& current, const BodyVelocity& target,
                           const KinematicLimits& lim, double dt_s) {
  const double dv = lim.max_accel_m_s2 * dt_s;
  const double dw = lim.max_alpha_rad_s2 * dt_s;
  return {current.v_m_s + std::clamp(target.v_m_s - current.v_m_s, -dv, dv),
          current.omega_rad_s + std::clamp(target.omega_rad_s - current.omega_rad_s, -dw, dw)};
}

}  // namespace parallax::control
