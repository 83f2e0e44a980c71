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
// Between the two, ablations of the oracle that take away one thing it knows at a time:
//   st-seen      only the walkers the camera's view (its HFOV, any range, occlusion ignored)
//                held within seen_for_s (by default the tracker's coast time; eval-policy
//                --seen-for); the others are not there;
//   st-now       every walker where it is now with its true velocity of the last step_s,
//                rolled forward at that velocity (a perfect 360° tracker that cannot know
//                where a walk turns);
//   st-seen-now  both: a perfect tracker of what the view held.
// And one that knows only what the robot knows, like st, with more of it remembered:
//   st-walks     st with mapping::WalkMemory: a person who paces a line is predicted along
//                it, turning back at the ends seen, also for memory_s after the tracker lost
//                them (the tracks without a trusted walk as in st);
//   st-look      st-walks that first stands at the start and sweeps its view about the goal's
//                bearing until every walk it trusts has both its ends seen (at least
//                look_min_s, at most look_max_s), then goes.
// And between st-walks and st-seen, to tell the memory's faults from the tracker's:
//   st-seen-walks  st-walks with the memory fed perfect tracks: each walker the view holds
//                (its HFOV, any range, occlusion ignored) at its true position and velocity,
//                under a stable id; the walkers in view and not in a trusted walk rolled
//                forward at that velocity, as st-seen-now; the grid as st;
//   st-seen-look   the same, watching first as st-look.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "firmware/mapping/walk_memory.hpp"
#include "sim_hal/world/footprint.hpp"
#include "tools/dqn/baselines.hpp"

namespace parallax::dqn {

// What the planner knows of the walkers: the tracks (st), the tracks and the walks remembered
// (st-walks), the walks learnt from perfect tracks (st-seen-walks) or the simulator's truth
// (the oracle and its ablations).
enum class Knowledge : std::uint8_t { kTracks, kWalks, kSeenWalks, kTruth };

struct SpaceTimeConfig {
  // Measured on random:3001-3050,moving=2 with the oracle (docs/experiments): a 3 s horizon
  // or a narrow beam prunes the sequences that wait or step aside.
  double segment_s = 0.5;           // each primitive is held this long
  int depth = 10;                   // segments: a 5 s horizon
  int beam = 128;                   // sequences kept after each segment
  double step_s = 0.1;              // collision checks along a segment
  double admit_clearance_m = 0.05;  // beyond the footprint (and the person's radius)
  double max_inflation_m = 0.3;     // st: a person's reach grows by its sigma up to this much
  double seen_for_s = 2.0;          // seen_only: PersonTrackerConfig::max_coast_s
  Knowledge knowledge = Knowledge::kTracks;
  bool seen_only = false;          // kTruth: only the walkers the view held (st-seen)
  bool constant_velocity = false;  // kTruth: walkers at their velocity now (st-now)
  bool look_first = false;  // kWalks, kSeenWalks: watch the walks from the start first (st-look)
  double look_min_s = 4.0;
  double look_max_s = 25.0;
  double look_sweep_rad = 0.7;  // either side of the goal's bearing
  double look_rate_rad_s = 1.0;
};

class SpaceTimePlanner final : public Controller {
 public:
  explicit SpaceTimePlanner(SpaceTimeConfig c = {}) : c_(c) {}
  // Needs the env's local map with people (use_grid and track_people).
  control::BodyVelocity act(const NavEnv& env) override;
  [[nodiscard]] std::string name() const override;

 private:
  // st-seen: when the view last held each walker (by obstacle id), and the time of the last
  // decision (a time that goes back is a new episode).
  // Clearance (m) at check k (time k · step_s from now) of a robot centred at (x, y).
  using Clearance = std::function<double(double, double, std::size_t)>;
  // The oracles' footprints at every check (truth[k], k ≥ 1).
  void truth_over_horizon(const NavEnv& env, std::size_t checks,
                          std::vector<std::vector<sim::Footprint>>& truth);
  // st-walks: feeds the walk memory; st-look: true with the command while still looking.
  bool update_walks_and_look(const NavEnv& env, control::BodyVelocity& look);
  // st-seen-walks: the walkers the view holds now as tracks (id: obstacle id + 1).
  void perfect_tracks(const NavEnv& env);
  // Where a walker may be at one check: the stretch from a to b of its line (a point, a == b,
  // when its walk's ends are known or for a track at constant velocity).
  struct Stretch {
    Eigen::Vector2d a;
    Eigen::Vector2d b;
  };
  using WalkerPath = std::vector<Stretch>;  // per check
  // Each trusted walk's person at every check (WalkMemory::predict_span), and the tracks the
  // walks stand for.
  void walks_over_horizon(const NavEnv& env, std::size_t checks, std::vector<WalkerPath>& paths,
                          std::unordered_set<std::uint32_t>& walked) const;
  // The beam search: the first command of the best sequence that lives longest.
  control::BodyVelocity search(const NavEnv& env, Clearance& clearance, int per_segment,
                               int depth) const;
  void note_seen(const NavEnv& env);
  [[nodiscard]] bool known(const sim::Footprint& f, double t_s) const;
  SpaceTimeConfig c_;
  std::unordered_map<int, double> last_seen_t_s_;
  mapping::WalkMemory walks_;
  std::vector<mapping::Track> perfect_;  // st-seen-walks: this decision's perfect tracks
  bool going_ = false;                   // st-look: done looking
  int sweep_ = 1;                        // st-look: +1 turning left, -1 right
  double last_t_s_ = -1.0;
};

}  // namespace parallax::dqn
