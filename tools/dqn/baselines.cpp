#include "tools/dqn/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "firmware/mapping/local_map.hpp"

namespace parallax::dqn {
namespace {
// The memory's and the grid's sectors are ranges from the robot centre over bearings
// around it; the camera's are depths from the eye over image columns.
bool robot_centred(const EnvConfig& cfg) {
  return cfg.use_memory || cfg.use_grid;
}
double sector_edge_rad(std::size_t i, const EnvConfig& cfg) {
  return cfg.use_grid ? mapping::GridConfig{}.sector_edges_rad[i] : cfg.memory.edges_rad[i];
}
}  // namespace

mapping::PeopleForecast forecast_tracked_people(const mapping::LocalMap& map,
                                                const control::Pose2& pose, double horizon_s,
                                                int steps, double footprint_radius_m,
                                                double max_inflation_m) {
  control::ShieldConfig horizon;
  horizon.horizon_s = horizon_s;
  horizon.rollout_steps = steps;
  horizon.footprint_radius_m = footprint_radius_m;
  mapping::PeopleForecastConfig fc;
  fc.margin_m = 0.0;
  fc.max_inflation_m = max_inflation_m;
  fc.max_range_m = std::numeric_limits<double>::infinity();
  fc.min_speed_mps = map.config().walking_min_speed_mps;
  mapping::PeopleForecast people(fc);
  people.update(map.tracker(), {pose.x_m, pose.y_m, pose.yaw_rad}, horizon);
  return people;
}

double sector_bearing_rad(std::size_t k, const EnvConfig& cfg) {
  if (robot_centred(cfg)) {
    const std::size_t i = std::min(k, control::kSectors - 1);
    return 0.5 * (sector_edge_rad(i, cfg) + sector_edge_rad(i + 1, cfg));
  }
  const double w = cfg.state.image_width_px;
  const double u = w * (static_cast<double>(k) + 0.5) / control::kSectors;
  const double cx = 0.5 * (w - 1.0);
  return std::atan((cx - u) / cfg.robot.camera.fx_px());
}

control::BodyVelocity DqnController::act(const NavEnv& env) {
  const control::QValues q = policy_.q_values(env.state());
  control::ShieldResult sh;
  if (env.shield_active()) sh = env.shield(q);
  return control::choose_action(q, env.shield_active() ? &sh : nullptr, env.heading_error_rad(),
                                env.config().actions)
      .velocity;
}

namespace {
// Sector distances and goal from the normalised state, the way any consumer of it must.
struct Decoded {
  std::array<double, control::kSectors> d_m{};
  double goal_m = 0.0;
  double heading_rad = 0.0;
};
Decoded decode(const NavEnv& env) {
  const auto& s = env.state();
  const auto& c = env.config().state;
  Decoded d;
  for (std::size_t k = 0; k < control::kSectors; ++k)
    d.d_m[k] = s[k] * c.max_range_m;
  d.goal_m = s[control::kSectors] * c.goal_range_m;
  d.heading_rad = s[control::kSectors + 1] * M_PI;
  return d;
}
}  // namespace

control::BodyVelocity ApfController::act(const NavEnv& env) {
  const Decoded d = decode(env);
  const EnvConfig& cfg = env.config();
  double fx = c_.attract_gain * std::cos(d.heading_rad);
  double fy = c_.attract_gain * std::sin(d.heading_rad);
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < control::kSectors; ++k) {
    const double r = std::max(d.d_m[k] - cfg.robot.chassis.footprint_radius_m, 0.05);
    nearest = std::min(nearest, d.d_m[k]);
    if (d.d_m[k] >= c_.influence_m) continue;
    const double mag = c_.repulse_gain * (1.0 / r - 1.0 / c_.influence_m) / (r * r);
    const double th = sector_bearing_rad(k, cfg);
    fx -= mag * std::cos(th);
    fy -= mag * std::sin(th);
  }
  const double steer = std::atan2(fy, fx);
  const double v_max = cfg.actions.v_base_m_s;
  const double slow = std::clamp((nearest - 0.25) / std::max(c_.slow_range_m, 1e-3), 0.15, 1.0);
  const double v = v_max * std::max(std::cos(steer), 0.1) * slow;
  const double w = std::clamp(c_.turn_gain * steer, -cfg.robot.limits.max_angular_rad_s,
                              cfg.robot.limits.max_angular_rad_s);
  return {v, w};
}

control::BodyVelocity DwaController::act(const NavEnv& env) {
  const Decoded d = decode(env);
  const EnvConfig& cfg = env.config();
  const double wmax = cfg.robot.limits.max_angular_rad_s;
  // Obstacle points in the body frame, only real readings: each sector reading becomes an
  // arc of kArc points across the sector's bearing span (the reading may be anywhere in
  // it), at range d from the robot centre (memory sectors) or depth d from the eye
  // (camera sectors).
  constexpr int kArc = 5;
  std::array<Eigen::Vector2d, control::kSectors * kArc> pts{};
  std::array<bool, control::kSectors * kArc> real{};
  const double w_px = cfg.state.image_width_px;
  const double cx = 0.5 * (w_px - 1.0);
  for (std::size_t k = 0; k < control::kSectors; ++k) {
    double hi = 0.0, lo = 0.0;  // bearing span
    if (robot_centred(cfg)) {
      hi = sector_edge_rad(k, cfg);
      lo = sector_edge_rad(k + 1, cfg);
    } else {
      hi = std::atan((cx - w_px * static_cast<double>(k) / control::kSectors) /
                     cfg.robot.camera.fx_px());
      lo = std::atan((cx - w_px * static_cast<double>(k + 1) / control::kSectors) /
                     cfg.robot.camera.fx_px());
    }
    for (int j = 0; j < kArc; ++j) {
      const std::size_t i = k * kArc + static_cast<std::size_t>(j);
      real[i] = d.d_m[k] < cfg.state.max_range_m - 1e-6;
      const double th = hi + (lo - hi) * (j + 0.5) / kArc;
      pts[i] = robot_centred(cfg)
                   ? Eigen::Vector2d(d.d_m[k] * std::cos(th), d.d_m[k] * std::sin(th))
                   : Eigen::Vector2d(cfg.robot.camera.mount_forward_m + d.d_m[k],
                                     d.d_m[k] * std::tan(th));
    }
  }
  const double radius = cfg.robot.chassis.footprint_radius_m;
  // The arc in the body frame against the points: the clearance reached over horizon_s.
  auto rollout = [&](double v, double w) {
    WindowRollout r{c_.clearance_cap_m, 0.0, 0.0, 0.0};
    const int steps = 10;
    const double h = c_.horizon_s / steps;
    for (int s = 0; s < steps; ++s) {
      r.x_m += v * h * std::cos(r.yaw_rad + 0.5 * w * h);
      r.y_m += v * h * std::sin(r.yaw_rad + 0.5 * w * h);
      r.yaw_rad += w * h;
      for (std::size_t k = 0; k < pts.size(); ++k) {
        if (!real[k]) continue;
        r.clearance_m =
            std::min(r.clearance_m, (pts[k] - Eigen::Vector2d(r.x_m, r.y_m)).norm() - radius);
      }
    }
    return r;
  };
  return best_in_window(env, c_, 0.02, d.goal_m * std::cos(d.heading_rad),
                        d.goal_m * std::sin(d.heading_rad), rollout,
                        {0.0, d.heading_rad > 0 ? wmax : -wmax});
}

}  // namespace parallax::dqn
