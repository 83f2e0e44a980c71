// Controllers for evaluation: the frozen DQN (firmware inference) and classical baselines
// that see the same 7-value state (de-normalised with the same StateConfig):
//   ApfController  artificial potential field: attraction to the goal bearing, repulsion
//                  from each sector's reading closer than influence_m, steer to the sum.
//   DwaController  dynamic window: (v, ω) samples reachable within one decision under the
//                  acceleration limits, each arc rolled out for horizon_s against the
//                  sector readings taken as obstacle points; score = heading + clearance +
//                  speed (Fox et al. 1997 weights form).
#pragma once

#include <memory>
#include <string>

#include "firmware/control/policy.hpp"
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

class DwaController final : public Controller {
 public:
  explicit DwaController(DwaConfig c = {}) : c_(c) {}
  control::BodyVelocity act(const NavEnv& env) override;
  [[nodiscard]] std::string name() const override { return "dwa"; }

 private:
  DwaConfig c_;
};

// Bearing (rad, CCW positive) of sector k's centre column.
double sector_bearing_rad(std::size_t k, const EnvConfig& cfg);

}  // namespace parallax::dqn
