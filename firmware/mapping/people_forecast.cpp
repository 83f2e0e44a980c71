#include "firmware/mapping/people_forecast.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::mapping {
namespace {

bool finite(double v) {
  return std::isfinite(v);
}

}  // namespace

void PeopleForecast::update(const PersonTracker& tracker, const GridPose& robot,
                            const control::ShieldConfig& c) {
  count_ = 0;
  steps_ = std::clamp(c.rollout_steps, 1, control::kMaxShieldSteps);
  if (!finite(robot.x_m) || !finite(robot.y_m) || !finite(c.horizon_s) ||
      !finite(c.footprint_radius_m))
    return;
  const double dt = std::max(c.horizon_s, 0.0) / steps_;
  const double base = c.footprint_radius_m + tracker.config().person_radius_m + cfg_.margin_m;
  for (const Track& t : tracker.tracks()) {
    if (count_ >= people_.size()) break;
    if (!t.walking(cfg_.min_speed_mps)) continue;
    if (!finite(t.x_m()) || !finite(t.y_m())) continue;
    const double d0 = std::hypot(t.x_m() - robot.x_m, t.y_m() - robot.y_m);
    if (!(d0 <= cfg_.max_range_m)) continue;
    PersonForecast& f = people_[count_++];
    f.track_id = t.id;
    f.start_distance_m = d0;
    for (int s = 0; s <= steps_; ++s) {
      const TrackPrediction p = tracker.predict(t, dt * s);
      const double sigma = position_sigma_m(p.cov_m2);
      f.x_m[static_cast<std::size_t>(s)] = p.x_m;
      f.y_m[static_cast<std::size_t>(s)] = p.y_m;
      f.reach_m[static_cast<std::size_t>(s)] =
          base + std::min(cfg_.sigma_scale * (finite(sigma) ? sigma : 0.0), cfg_.max_inflation_m);
    }
  }
}

bool PeopleForecast::touches(double x_m, double y_m, int step) const {
  if (step < 1 || step > steps_) return false;
  const auto s = static_cast<std::size_t>(step);
  for (std::size_t i = 0; i < count_; ++i) {
    const PersonForecast& f = people_[i];
    const double dx = x_m - f.x_m[s];
    const double dy = y_m - f.y_m[s];
    const double d2 = dx * dx + dy * dy;
    const double r = std::min(f.reach_m[s], f.start_distance_m);
    if (d2 < r * r) return true;
  }
  return false;
}

}  // namespace parallax::mapping
