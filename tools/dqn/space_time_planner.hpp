// SpaceTimePlanner: a planner in space and time for the walker scenarios (eval-policy
// --controller st|st-oracle --grid --subgoal --people). A beam search over sequences of
// motion primitives, each (v, ω) held for segment_s under the robot's acceleration limits,
// depth segments deep; a sequence that comes within admit_clearance_m of a person (where the
// person will be then), an obstacle or a wall dies. Of the sequences that live longest, the
// one nearest the local map's target (the subgoal or the goal) summed over its segments' ends
// gives the first command (summed, so that of two ways to the same end the one that goes now
// wins over the one that waits first: otherwise the replanning robot waits forever);
// replanned every decision. Where VO looks at one arc at a time, this one can wait, step
// aside and go again.
//   st         what the robot knows: the grid's occupied cells and the tracked people rolled
//              forward (PersonTracker::predict, the reach widened by the predicted sigma, as
//              the shield's people forecast does);
//   st-oracle  an upper bound, not a controller: the simulator's footprints at each time,
//              every walker seen or not, its future exactly as it will walk (VoConfig::oracle's
//              truth): what perfect 360° foresight and a planner in time would allow this
//              robot (docs/experiments/space-time-planner-2026-12-25.md).
#pragma once

#include "tools/dqn/baselines.hpp"

namespace parallax::dqn {

struct SpaceTimeConfig {
  // Measured on random:3001-3050,moving=2 with the oracle (docs/experiments): a 3 s horizon
  // or a narrow beam prunes the sequences that wait or step aside.
  double segment_s = 0.5;           // each primitive is held this long
  int depth = 10;                   // segments: a 5 s horizon
  int beam = 128;                   // sequences kept after each segment
  double step_s = 0.1;              // collision checks along a segment
  double admit_clearance_m = 0.05;  // beyond the footprint (and the person's radius)
  double max_inflation_m = 0.3;     // st: a person's reach grows by its sigma up to this much
  bool oracle = false;
};

class SpaceTimePlanner final : public Controller {
 public:
  explicit SpaceTimePlanner(SpaceTimeConfig c = {}) : c_(c) {}
  // Needs the env's local map with people (use_grid and track_people).
  control::BodyVelocity act(const NavEnv& env) override;
  [[nodiscard]] std::string name() const override { return c_.oracle ? "st-oracle" : "st"; }

 private:
  SpaceTimeConfig c_;
};

}  // namespace parallax::dqn
