// Evaluation of a controller over a list of worlds: one episode per world, the metrics of
// the paper's comparison (success/collision/timeout rates; medians of path ratio = driven ÷ planner
// shortest, min clearance and time to goal over successful runs).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim_hal/world/world.hpp"
#include "tools/dqn/baselines.hpp"

namespace parallax::dqn {

struct EpisodeRecord {
  std::string world;
  control::StepOutcome outcome = control::StepOutcome::kRunning;
  bool timeout = false;
  bool collision_at_fault = false;  // a collision the robot drove into (sim::robot_at_fault)
  int steps = 0;
  double reward = 0.0;
  double path_m = 0.0;
  double shortest_m = 0.0;
  double min_clearance_m = 0.0;
  std::vector<Eigen::Vector2d> trajectory_m;
  // With keep_trajectory and reactive walkers: the world at the episode's end, its walkers'
  // tracks included (what they actually walked), for maps.
  std::optional<sim::World> walked_world;
};

struct EvalSummary {
  int episodes = 0;
  double success_rate = 0.0;
  double collision_rate = 0.0;
  // Collisions split by fault (sim::robot_at_fault): the robot moving into the contact,
  // or hit while stopped or moving away. Their sum is collision_rate.
  double at_fault_collision_rate = 0.0;
  double not_at_fault_collision_rate = 0.0;
  double timeout_rate = 0.0;
  double path_ratio_median = 0.0;
  double min_clearance_m_median = 0.0;
  double time_to_goal_s_median = 0.0;
  std::vector<EpisodeRecord> runs;
};

// "random:A-B[,size=WxH][,obstacles=N][,moving=M][,walkers=...]", "crowd:A-B[,n=N][,...]"
// or "clutter:A-B[,density=D][,...]" → worlds of seeds A..B; or a single make_world() spec;
// "SPEC+SPEC+...": their worlds in order. Empty result + error on failure.
std::vector<sim::World> worlds_from_spec(const std::string& spec, std::string& error);

EpisodeRecord run_episode(NavEnv& env, Controller& c, bool keep_trajectory);

// Makes each episode's observation source; empty = NavEnv's analytic default.
using SourceFactory = std::function<std::unique_ptr<ObservationSource>()>;

EvalSummary evaluate(const std::vector<sim::World>& worlds, Controller& c, const EnvConfig& cfg,
                     std::uint64_t seed, bool keep_trajectories = false,
                     const SourceFactory& make_source = {});

double median(std::vector<double> v);

}  // namespace parallax::dqn
