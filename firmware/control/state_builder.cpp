#include "firmware/control/state_builder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace parallax::control {

void SectorAccumulator::clear() {
  d_.nearest_m.fill(cfg_.max_range_m);
  rejected_ = 0;
}

std::size_t SectorAccumulator::sector_of(double u_px) const {
  const double w = std::max(cfg_.image_width_px, 1);
  const double u = std::clamp(u_px, 0.0, w - 1e-9);
  return std::min(static_cast<std::size_t>(u * kSectors / w), kSectors - 1);
}

void SectorAccumulator::add(double u_left_px, double u_right_px, double distance_m) {
  if (!std::isfinite(distance_m) || distance_m <= 0.0 || !std::isfinite(u_left_px) ||
      !std::isfinite(u_right_px)) {
    ++rejected_;
    return;
  }
  const double d = std::clamp(distance_m, cfg_.min_range_m, cfg_.max_range_m);
  const std::size_t a = sector_of(std::min(u_left_px, u_right_px));
  const std::size_t b = sector_of(std::max(u_left_px, u_right_px));
  for (std::size_t s = a; s <= b; ++s)
    d_.nearest_m[s] = std::min(d_.nearest_m[s], d);
}

GoalRelative goal_relative(const Pose2& pose, double goal_x_m, double goal_y_m) {
  const double dx = goal_x_m - pose.x_m;
  const double dy = goal_y_m - pose.y_m;
  return {std::hypot(dx, dy), wrap_angle_rad(std::atan2(dy, dx) - pose.yaw_rad)};
}

PolicyState build_state(const SectorDistances& sectors, const GoalRelative& goal,
                        const StateConfig& c) {
  PolicyState s{};
  for (std::size_t i = 0; i < kSectors; ++i) {
    const double d = std::isfinite(sectors.nearest_m[i]) ? sectors.nearest_m[i] : c.max_range_m;
    s[i] = static_cast<float>(std::clamp(d, c.min_range_m, c.max_range_m) / c.max_range_m);
  }
  const double gd = std::isfinite(goal.distance_m) ? goal.distance_m : c.goal_range_m;
  s[kSectors] = static_cast<float>(std::clamp(gd, 0.0, c.goal_range_m) / c.goal_range_m);
  const double h = std::isfinite(goal.heading_error_rad) ? goal.heading_error_rad : 0.0;
  s[kSectors + 1] = static_cast<float>(wrap_angle_rad(h) / std::numbers::pi);
  return s;
}

void set_closing_speeds(PolicyState& state, const SectorClosing& closing) {
  for (std::size_t k = 0; k < kSectors; ++k) {
    const double c = closing.closing_mps[k];
    state[kStateSize + k] =
        static_cast<float>(std::isfinite(c) ? std::clamp(c, 0.0, kMaxClosingSpeedMps) : 0.0);
  }
}

}  // namespace parallax::control
