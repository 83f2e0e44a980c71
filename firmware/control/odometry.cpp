#include "firmware/control/odometry.hpp"

#include <cmath>
#include <numbers>

namespace parallax::control {

double wrap_angle_rad(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

Pose2 integrate_arc(const Pose2& p, double ds_left_m, double ds_right_m, double track_width_m) {
  const double ds = 0.5 * (ds_left_m + ds_right_m);
  const double dth = (ds_right_m - ds_left_m) / track_width_m;
  Pose2 out = p;
  if (std::fabs(dth) < 1e-9) {
    // Straight (to first order in dth, the midpoint heading is exact enough: error ~ds·dth²).
    const double mid = p.yaw_rad + 0.5 * dth;
    out.x_m += ds * std::cos(mid);
    out.y_m += ds * std::sin(mid);
  } else {
    const double r = ds / dth;  // signed turn radius of the body centre
    out.x_m += r * (std::sin(p.yaw_rad + dth) - std::sin(p.yaw_rad));
    out.y_m -= r * (std::cos(p.yaw_rad + dth) - std::cos(p.yaw_rad));
  }
  out.yaw_rad = wrap_angle_rad(p.yaw_rad + dth);
  return out;
}

void Odometry::reset(const Pose2& pose, std::int32_t left_ticks, std::int32_t right_ticks) {
  pose_ = pose;
  last_left_ = left_ticks;
  last_right_ = right_ticks;
  initialised_ = true;
  distance_m_ = 0.0;
}

void Odometry::update(std::int32_t left_ticks, std::int32_t right_ticks) {
  if (!initialised_) {
    reset(pose_, left_ticks, right_ticks);
    return;
  }
  // Unsigned subtraction, then back to signed: correct across the int32 wrap.
  const auto dl = static_cast<std::int32_t>(static_cast<std::uint32_t>(left_ticks) -
                                            static_cast<std::uint32_t>(last_left_));
  const auto dr = static_cast<std::int32_t>(static_cast<std::uint32_t>(right_ticks) -
                                            static_cast<std::uint32_t>(last_right_));
  last_left_ = left_ticks;
  last_right_ = right_ticks;
  const double m_per_tick = 2.0 * std::numbers::pi * geom_.wheel_radius_m / geom_.ticks_per_rev;
  const double ds_l = dl * m_per_tick;
  const double ds_r = dr * m_per_tick;
  pose_ = integrate_arc(pose_, ds_l, ds_r, geom_.track_width_m);
  distance_m_ += std::fabs(0.5 * (ds_l + ds_r));
}

}  // namespace parallax::control
