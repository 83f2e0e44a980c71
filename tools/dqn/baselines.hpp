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
  double repulse_gain = 0.6;
  double influence_m = 1.2;
  double turn_gain = 2.0;  // ω = turn_gain · steering angle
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
  double clearance_weight = 1.2;
  double speed_weight = 0.3;
  double clearance_cap_m = 1.0;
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
