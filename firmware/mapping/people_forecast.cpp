#include "firmware/mapping/people_forecast.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::mapping {
namespace {

bool finite(double v) {
  return std::isfinite(v);
}

// True when a trusted walk stands for track `id` (its person is forecast by the walk).
bool walked(const WalkMemory* walks, std::uint32_t id) {
  if (walks == nullptr || id == 0) return false;
  for (const Walk& w : walks->walks()) {
    if (w.track_id == id && walks->trusted(w)) return true;
  }
  return false;
}

}  // namespace

double squared_distance_to_stretch_m2(double x, double y, double ax, double ay, double bx,
                                      double by) {
  const double abx = bx - ax;
  const double aby = by - ay;
  const double len2 = abx * abx + aby * aby;
  const double u =
      len2 > 1e-12 ? std::clamp(((x - ax) * abx + (y - ay) * aby) / len2, 0.0, 1.0) : 0.0;
  const double dx = x - (ax + u * abx);
  const double dy = y - (ay + u * aby);
  return dx * dx + dy * dy;
}

double distance_to_stretch_m(double x, double y, double ax, double ay, double bx, double by) {
  return std::sqrt(squared_distance_to_stretch_m2(x, y, ax, ay, bx, by));
}

double PersonForecast::squared_distance_m2(double x, double y, std::size_t s) const {
  return squared_distance_to_stretch_m2(x, y, x_m[s], y_m[s], x1_m[s], y1_m[s]);
}

double PersonForecast::distance_m(double x, double y, std::size_t s) const {
  return std::sqrt(squared_distance_m2(x, y, s));
}

bool PeopleForecast::add_walk(const WalkMemory& walks, const Walk& w, const GridPose& robot,
                              double frame_t_s, double dt_s, double reach_m) {
  PersonForecast& f = people_[count_];
  WalkSpan span;
  for (int s = 0; s <= steps_; ++s) {
    if (!walks.predict_span(w, frame_t_s + dt_s * s, span)) return false;
    const auto k = static_cast<std::size_t>(s);
    f.x_m[k] = span.x0_m;
    f.y_m[k] = span.y0_m;
    f.x1_m[k] = span.x1_m;
    f.y1_m[k] = span.y1_m;
    f.reach_m[k] = reach_m;
  }
  f.start_distance_m = f.distance_m(robot.x_m, robot.y_m, 0);
  if (!(f.start_distance_m <= cfg_.max_range_m)) return false;
  f.track_id = w.track_id;
  f.walk = true;
  ++count_;
  return true;
}

void PeopleForecast::update(const PersonTracker& tracker, const GridPose& robot,
                            const control::ShieldConfig& c, const WalkMemory* walks,
                            double frame_t_s) {
  count_ = 0;
  steps_ = std::clamp(c.rollout_steps, 1, control::kMaxShieldSteps);
  if (!finite(robot.x_m) || !finite(robot.y_m) || !finite(c.horizon_s) ||
      !finite(c.footprint_radius_m) || !finite(frame_t_s))
    return;
  const double dt = std::max(c.horizon_s, 0.0) / steps_;
  const double base = c.footprint_radius_m + tracker.config().person_radius_m + cfg_.margin_m;
  if (walks != nullptr) {
    for (const Walk& w : walks->walks()) {
      if (count_ >= people_.size()) break;
      if (walks->trusted(w)) (void)add_walk(*walks, w, robot, frame_t_s, dt, base);
    }
  }
  for (const Track& t : tracker.tracks()) {
    if (count_ >= people_.size()) break;
    if (!t.walking(cfg_.min_speed_mps) || walked(walks, t.id)) continue;
    if (!finite(t.x_m()) || !finite(t.y_m())) continue;
    const double d0 = std::hypot(t.x_m() - robot.x_m, t.y_m() - robot.y_m);
    if (!(d0 <= cfg_.max_range_m)) continue;
    PersonForecast& f = people_[count_++];
    f.track_id = t.id;
    f.walk = false;
    f.start_distance_m = d0;
    for (int s = 0; s <= steps_; ++s) {
      const TrackPrediction p = tracker.predict(t, dt * s);
      const double sigma = position_sigma_m(p.cov_m2);
      f.x_m[static_cast<std::size_t>(s)] = p.x_m;
      f.y_m[static_cast<std::size_t>(s)] = p.y_m;
      f.x1_m[static_cast<std::size_t>(s)] = p.x_m;
      f.y1_m[static_cast<std::size_t>(s)] = p.y_m;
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
    // Squared: this runs for every rollout sample of every action the shield tries.
    const double r = std::min(f.reach_m[s], f.start_distance_m);
    if (f.squared_distance_m2(x_m, y_m, s) < r * r) return true;
  }
  return false;
}

}  // namespace parallax::mapping
