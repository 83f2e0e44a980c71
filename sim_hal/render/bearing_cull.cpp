#include "sim_hal/render/bearing_cull.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim_hal/render/surface_style.hpp"

namespace parallax::sim {

BearingSpan bearing_span(double ox, double oy, double cos_yaw, double sin_yaw, double cx, double cy,
                         double r) {
  BearingSpan b;
  const double rx = cx - ox;
  const double ry = cy - oy;
  const double fwd = cos_yaw * rx + sin_yaw * ry;
  const double left = -sin_yaw * rx + cos_yaw * ry;
  const double d = std::hypot(fwd, left);
  if (d <= r * 1.0001) {
    b.everywhere = true;
    return b;
  }
  const double centre = std::atan2(left, fwd);
  const double half = std::asin(r / d);
  const double psi_left = centre + half;
  const double psi_right = centre - half;
  constexpr double kQuarter = 0.5 * std::numbers::pi;
  b.nowhere = psi_right >= kQuarter || psi_left <= -kQuarter;
  b.open_left = psi_left >= kQuarter;
  b.open_right = psi_right <= -kQuarter;
  if (!b.open_left) b.tan_left = std::tan(psi_left);
  if (!b.open_right) b.tan_right = std::tan(psi_right);
  return b;
}

bool span_columns(const BearingSpan& b, const StereoRig& rig, double fwd, int& u0, int& u1) {
  u0 = 0;
  u1 = rig.width_px - 1;
  if (b.everywhere) return true;
  if (b.nowhere) return false;
  if (!(fwd > 1e-6)) return true;  // a ray row looking (nearly) straight down or up: no cull
  // Clamped in double before converting: tan may be huge near ±90°.
  auto column = [&](double t) {
    return std::clamp(rig.cx_px - rig.fx_px * fwd * t, -4.0, rig.width_px + 4.0);
  };
  if (!b.open_left) u0 = std::max(u0, floor_int(column(b.tan_left)) - 1);
  if (!b.open_right) u1 = std::min(u1, -floor_int(-column(b.tan_right)) + 1);
  return u0 <= u1;
}

}  // namespace parallax::sim
