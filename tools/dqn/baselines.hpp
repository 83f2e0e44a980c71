// Controllers for evaluation: the frozen DQN (firmware inference) and classical baselines
// that see the same 7-value state (de-normalised with the same StateConfig):
//   ApfController  artificial potential field: attraction to the goal bearing, repulsion
//                  from each sector's reading closer than influence_m, steer to the sum.
//   DwaController  dynamic window: (v, ω) samples reachable within one decision under the
//                  acceleration limits, each arc rolled out for horizon_s against the
//                  sector readings taken as obstacle points; score = heading + clearance +
//                  speed (Fox et al. 1997 weights form).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "firmware/control/policy.hpp"
#include "firmware/mapping/people_forecast.hpp"
#include "tools/dqn/env.hpp"

namespace parallax::dqn {

class Controller {
 public:
  virtual ~Controller() = default;
  virtual control::BodyVelocity act(const NavEnv& env) = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

class DqnController final : public Controller {
 public:
  explicit DqnController(const control::Policy& p) : policy_(p) {}
  control::BodyVelocity act(const NavEnv& env) override;
  [[nodiscard]] std::string name() const override { return "dqn"; }

 private:
  const control::Policy& policy_;
};

struct ApfConfig {
  double attract_gain = 1.0;
  // Tuned on random:1-100 with the memory state (README.md); the old values were
  // repulse 0.6, influence 1.2, turn 2.0, slow 0.75.
  double repulse_gain = 0.2;
  double influence_m = 0.7;
  double turn_gain = 3.0;     // ω = turn_gain · steering angle
  double slow_range_m = 0.2;  // speed ramps from 15 % at 0.25 m to 100 % at 0.25 + this
};

class ApfController final : public Controller {
 public:
  explicit ApfController(ApfConfig c = {}) : c_(c) {}
  control::BodyVelocity act(const NavEnv& env) override;
  [[nodiscard]] std::string name() const override { return "apf"; }

 private:
  ApfConfig c_;
};

struct DwaConfig {
  double horizon_s = 1.5;
  int v_samples = 6;
  int w_samples = 11;
  double heading_weight = 1.0;
  // Tuned (README.md); the old 1.2 / 0.3 / 1.0 made stopping score best: robot did not move.
  double clearance_weight = 0.5;
  double speed_weight = 1.0;
  double clearance_cap_m = 0.6;
};

// One dynamic-window sample after its rollout: its clearance (m beyond the footprint,
// capped) and its end pose, in the frame of the goal given to best_in_window.
struct WindowRollout {
  double clearance_m = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// The dynamic window's best (v, ω): c.v_samples × c.w_samples samples reachable within one
// decision under the robot's limits, each rolled out by `rollout` (a sample whose clearance
// is at most admit_m is inadmissible), scored heading to (goal_x_m, goal_y_m) from the end
// pose + clearance (capped at c.clearance_cap_m) + speed with c's weights. `fallback` when
// none is admissible. The DWA and VO baselines differ only in their rollouts.
template <class Rollout>
control::BodyVelocity best_in_window(const NavEnv& env, const DwaConfig& c, double admit_m,
                                     double goal_x_m, double goal_y_m, Rollout&& rollout,
                                     control::BodyVelocity fallback);

class DwaController final : public Controller {
 public:
  explicit DwaController(DwaConfig c = {}) : c_(c) {}
  control::BodyVelocity act(const NavEnv& env) override;
  [[nodiscard]] std::string name() const override { return "dwa"; }

 private:
  DwaConfig c_;
};

// The tracked people rolled forward for a walker baseline's rollouts (VO, st): every track
// from any range, its reach without the shield's margin (the baseline's admit clearance is
// its margin), widened by the predicted sigma up to max_inflation_m; `steps` samples over
// horizon_s from `pose`.
mapping::PeopleForecast forecast_tracked_people(const mapping::LocalMap& map,
                                                const control::Pose2& pose, double horizon_s,
                                                int steps, double footprint_radius_m,
                                                double max_inflation_m);

// Bearing (rad, CCW positive) of sector k's centre column.
double sector_bearing_rad(std::size_t k, const EnvConfig& cfg);

template <class Rollout>
control::BodyVelocity best_in_window(const NavEnv& env, const DwaConfig& c, double admit_m,
                                     double goal_x_m, double goal_y_m, Rollout&& rollout,
                                     control::BodyVelocity fallback) {
  const EnvConfig& cfg = env.config();
  const double dt = cfg.actions.decision_period_s;
  const double vmax = cfg.robot.limits.max_linear_m_s;
  const double wmax = cfg.robot.limits.max_angular_rad_s;
  const double dv = cfg.robot.limits.max_linear_accel_m_s2 * dt;
  const double dw = cfg.robot.limits.max_angular_accel_rad_s2 * dt;
  const control::BodyVelocity cur = env.velocity();
  double best = -std::numeric_limits<double>::infinity();
  control::BodyVelocity pick = fallback;
  for (int i = 0; i < c.v_samples; ++i) {
    const double v =
        std::clamp(cur.v_m_s - dv + 2 * dv * i / std::max(c.v_samples - 1, 1), 0.0, vmax);
    for (int j = 0; j < c.w_samples; ++j) {
      const double w =
          std::clamp(cur.omega_rad_s - dw + 2 * dw * j / std::max(c.w_samples - 1, 1), -wmax, wmax);
      const WindowRollout r = rollout(v, w);
      if (r.clearance_m <= admit_m) continue;
      const double to_goal = std::atan2(goal_y_m - r.y_m, goal_x_m - r.x_m) - r.yaw_rad;
      const double head = 1.0 - std::fabs(std::remainder(to_goal, 2 * M_PI)) / M_PI;
      const double score = c.heading_weight * head +
                           c.clearance_weight * r.clearance_m / c.clearance_cap_m +
                           c.speed_weight * v / vmax;
      if (score > best) {
        best = score;
        pick = {v, w};
      }
    }
  }
  return pick;
}

}  // namespace parallax::dqn
