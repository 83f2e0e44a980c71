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
  const control::BodyVelocity turn{0.0, env.heading_error_rad() > 0 ? wmax : -wmax};
  if (map == nullptr) return turn;
  const control::Pose2& pose = env.pose();
  const double radius = cfg.robot.chassis.footprint_radius_m;
  const int steps = std::clamp(c_.steps, 1, kMaxSteps);
  const double h = c_.window.horizon_s / steps;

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
  // The arc from the pose (odometry frame) against the grid and the people in time.
  auto rollout = [&](double v, double w) {
    WindowRollout r{c_.window.clearance_cap_m, pose.x_m, pose.y_m, pose.yaw_rad};
    for (int s = 1; s <= steps && r.clearance_m > c_.admit_clearance_m; ++s) {
      r.x_m += v * h * std::cos(r.yaw_rad + 0.5 * w * h);
      r.y_m += v * h * std::sin(r.yaw_rad + 0.5 * w * h);
      r.yaw_rad += w * h;
      const auto si = static_cast<std::size_t>(s);
      double c =
          map->grid().nearest_occupied_m(r.x_m, r.y_m, radius + c_.window.clearance_cap_m) - radius;
      for (const sim::Footprint& f : truth[si])
        c = std::min(c, sim::signed_distance_m(f, {r.x_m, r.y_m}) - radius);
      for (std::size_t k = 0; k < n; ++k)
        c = std::min(
            c, std::hypot(r.x_m - people[k].x[si], r.y_m - people[k].y[si]) - people[k].reach[si]);
      r.clearance_m = std::min(r.clearance_m, c);
    }
    return r;
  };
  return best_in_window(env, c_.window, c_.admit_clearance_m, map->view().target_x_m,
                        map->view().target_y_m, rollout, turn);
}

}  // namespace parallax::dqn
