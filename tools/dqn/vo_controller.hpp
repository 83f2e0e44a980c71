// VoController: a velocity-obstacle baseline on the same perception as the DQN with tracked
// people (eval-policy --controller vo --grid --people). The dynamic window's (v, ω) samples
// (as DwaController's: reachable within one decision under the robot's limits), each rolled
// out over horizon_s; a sample is inadmissible when the robot would come within
// admit_clearance_m of the grid's occupied cells or of a tracked person where the person
// will be at that time (PersonTracker::predict, the reach widened by the predicted sigma,
// as the people forecast widens it). Of the admissible samples the best score of heading to
// the local map's target (the subgoal or the goal), clearance (capped) and speed wins; with
// none, the robot turns in place towards the target. One-sided, non-reciprocal (the robot
// does not assume that people yield): the ORCA-style baseline of the people-tracking
// evaluation (docs/person-tracker.md). With VoConfig::oracle it sees every person's true
// future instead: what perfect 360° perception and prediction would allow this robot.
#pragma once

#include "tools/dqn/baselines.hpp"

namespace parallax::dqn {

struct VoConfig {
  // The window, its weights and the horizon (DWA's, over 2 s: a walker needs looking
  // further ahead than a wall).
  DwaConfig window = [] {
    DwaConfig w;
    w.horizon_s = 2.0;
    return w;
  }();
  int steps = 10;                   // rollout samples over the horizon (1..32)
  double admit_clearance_m = 0.05;  // beyond the footprint (and the person's radius)
  double max_inflation_m = 0.3;     // a person's reach grows by its sigma up to this much
  // An upper bound, not a controller: the people are the simulator's, at their true
  // positions at each step's time (every walker, seen or not, and its future exactly as it
  // will walk: a blind walker's polyline), instead of the tracker's forecast.
  bool oracle = false;
};

class VoController final : public Controller {
 public:
  explicit VoController(VoConfig c = {}) : c_(c) {}
  // Needs the env's local map with people (use_grid and track_people).
  control::BodyVelocity act(const NavEnv& env) override;
  [[nodiscard]] std::string name() const override { return c_.oracle ? "vo-oracle" : "vo"; }

 private:
  VoConfig c_;
};

}  // namespace parallax::dqn
