#include "tools/dqn/vo_controller.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "firmware/mapping/local_map.hpp"
#include "firmware/mapping/people_forecast.hpp"
#include "sim_hal/world/footprint.hpp"

namespace parallax::dqn {
namespace {

constexpr int kMaxSteps = control::kMaxShieldSteps;  // the forecast's capacity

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

  // The walking people where they will be at each step, over this rollout's horizon.
  const mapping::PeopleForecast people =
      forecast_tracked_people(*map, pose, c_.window.horizon_s, steps, radius, c_.max_inflation_m);
  std::size_t n = people.size();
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
      for (std::size_t k = 0; k < n; ++k) {
        const mapping::PersonForecast& p = people.person(k);
        c = std::min(c, p.distance_m(r.x_m, r.y_m, si) - p.reach_m[si]);
      }
      r.clearance_m = std::min(r.clearance_m, c);
    }
    return r;
  };
  return best_in_window(env, c_.window, c_.admit_clearance_m, map->view().target_x_m,
                        map->view().target_y_m, rollout, turn);
}

}  // namespace parallax::dqn
