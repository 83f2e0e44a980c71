#include "tools/dqn/vo_controller.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "firmware/mapping/local_map.hpp"
#include "sim_hal/world/footprint.hpp"

namespace parallax::dqn {
namespace {

constexpr int kMaxSteps = 32;

// Largest eigenvalue's square root of a 2×2 covariance.
double sigma_of(const Eigen::Matrix<double, 2, 2>& p) {
  const double m = 0.5 * (p(0, 0) + p(1, 1));
  const double d = 0.5 * (p(0, 0) - p(1, 1));
  return std::sqrt(std::max(m + std::sqrt(d * d + p(0, 1) * p(0, 1)), 0.0));
}

}  // namespace

control::BodyVelocity VoController::act(const NavEnv& env) {
  const EnvConfig& cfg = env.config();
  const mapping::LocalMap* map = env.local_map();
  const double wmax = cfg.robot.limits.max_angular_rad_s;
  const double toward = env.heading_error_rad() > 0 ? wmax : -wmax;
  if (map == nullptr) return {0.0, toward};
  const double dt = cfg.actions.decision_period_s;
  const double vmax = cfg.robot.limits.max_linear_m_s;
  const double dv = cfg.robot.limits.max_linear_accel_m_s2 * dt;
  const double dw = cfg.robot.limits.max_angular_accel_rad_s2 * dt;
  const control::BodyVelocity cur = env.velocity();
  const control::Pose2& pose = env.pose();
  const double radius = cfg.robot.chassis.footprint_radius_m;
  const int steps = std::clamp(c_.steps, 1, kMaxSteps);
  const double h = c_.horizon_s / steps;

  // The people where they will be at each step: centre and reach (robot + person + sigma).
  const mapping::PersonTracker& tracker = map->tracker();
  struct Future {
    std::array<double, kMaxSteps + 1> x{}, y{}, reach{};
  };
  std::array<Future, mapping::kMaxTracks> people{};
  std::size_t n = 0;
  for (const mapping::Track& t : tracker.tracks()) {
    if (!t.walking(map->config().walking_min_speed_mps) || n >= people.size()) continue;
    Future& f = people[n++];
    for (int s = 0; s <= steps; ++s) {
      const mapping::TrackPrediction p = tracker.predict(t, s * h);
      f.x[static_cast<std::size_t>(s)] = p.x_m;
      f.y[static_cast<std::size_t>(s)] = p.y_m;
      f.reach[static_cast<std::size_t>(s)] = radius + tracker.config().person_radius_m +
                                             std::min(sigma_of(p.cov_m2), c_.max_inflation_m);
    }
  }
  // The oracle's people: every person's footprints at each step's time.
  std::array<std::vector<sim::Footprint>, kMaxSteps + 1> truth;
  if (c_.oracle) {
    n = 0;
    for (int s = 1; s <= steps; ++s) {
      for (sim::Footprint& f : sim::robot_level_footprints(env.world(), env.time_s() + s * h, {},
                                                           sim::Movers::kInclude))
        if (f.kind == sim::ObstacleKind::kPerson) truth[static_cast<std::size_t>(s)].push_back(f);
    }
  }
  const double tx = map->view().target_x_m;
  const double ty = map->view().target_y_m;
  double best = -std::numeric_limits<double>::infinity();
  control::BodyVelocity pick{0.0, toward};
  for (int i = 0; i < c_.v_samples; ++i) {
    const double v =
        std::clamp(cur.v_m_s - dv + 2 * dv * i / std::max(c_.v_samples - 1, 1), 0.0, vmax);
    for (int j = 0; j < c_.w_samples; ++j) {
      const double w = std::clamp(cur.omega_rad_s - dw + 2 * dw * j / std::max(c_.w_samples - 1, 1),
                                  -wmax, wmax);
      double x = pose.x_m;
      double y = pose.y_m;
      double th = pose.yaw_rad;
      double clear = c_.clearance_cap_m;
      for (int s = 1; s <= steps && clear > c_.admit_clearance_m; ++s) {
        x += v * h * std::cos(th + 0.5 * w * h);
        y += v * h * std::sin(th + 0.5 * w * h);
        th += w * h;
        const double cap = radius + c_.clearance_cap_m;
        clear = std::min(clear, map->grid().nearest_occupied_m(x, y, cap) - radius);
        for (const sim::Footprint& f : truth[static_cast<std::size_t>(s)])
          clear = std::min(clear, sim::signed_distance_m(f, {x, y}) - radius);
        for (std::size_t k = 0; k < n; ++k) {
          const auto si = static_cast<std::size_t>(s);
          clear = std::min(
              clear, std::hypot(x - people[k].x[si], y - people[k].y[si]) - people[k].reach[si]);
        }
      }
      if (clear <= c_.admit_clearance_m) continue;
      const double to_goal = std::atan2(ty - y, tx - x) - th;
      const double head = 1.0 - std::fabs(std::remainder(to_goal, 2 * M_PI)) / M_PI;
      const double score = c_.heading_weight * head +
                           c_.clearance_weight * clear / c_.clearance_cap_m +
                           c_.speed_weight * v / vmax;
      if (score > best) {
        best = score;
        pick = {v, w};
      }
    }
  }
  return pick;
}

}  // namespace parallax::dqn
