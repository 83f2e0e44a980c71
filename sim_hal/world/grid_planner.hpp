// Shortest collision-free path for the robot's footprint: A* on an occupancy grid, then
// line-of-sight smoothing in continuous space.
//
// 1. OccupancyGrid (0.05 m cells) of the robot centre's free space.
// 2. A* over 8-connected cells (octile heuristic, admissible and consistent).
// 3. String pulling: keep only the grid points where the straight line from the last kept
//    point stops being collision-free (exact sweep test, contact.hpp).
// 4. Tautening: inner vertices slide towards their neighbours' chord, then a pattern
//    search moves them along the obstacles they wrap, and vertices are added beside
//    each corner so that arcs are followed by several short chords.
// Every reported segment passes the exact sweep test (with a 1 µm margin), so the path is
// feasible and its length is an upper bound of the true shortest length. Measured error
// (tests): exact with a clear line of sight, +0.006 % to +0.04 % around one pillar. A* may
// still pick the wrong side of an obstacle when two routes differ by less than the octile
// metric's bias (up to 8 %); smoothing keeps the side (see WORLD_FORMAT.md, "Planner").
// Cost (Release, this machine): 0.7 ms for paper6x6, 1.3 ms for paper7x10.
#pragma once

#include <string>
#include <vector>

#include "sim_hal/world/footprint.hpp"

namespace parallax::sim {

struct PlannerOptions {
  double cell_m = 0.05;
  RobotDisc robot{};
  // Walking persons are left out by default: their paths cross the route and the robot
  // can wait for them, so they do not make a world infeasible.
  Movers movers = Movers::kExclude;
  double t_s = 0.0;  // when movers are included, they are frozen where they are at t_s
};

struct PlanResult {
  bool feasible = false;
  std::vector<Eigen::Vector2d> path_m;  // start ... goal, after smoothing
  double length_m = 0.0;                // of path_m
  double grid_length_m = 0.0;           // of the raw A* path (before smoothing)
  std::size_t expanded_cells = 0;
  std::string message;  // why there is no path; empty when feasible
};

PlanResult plan_path(const World& w, const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m,
                     const PlannerOptions& options = {});

// From the world's start to its goal.
PlanResult plan_start_to_goal(const World& w, const PlannerOptions& options = {});

double polyline_length_m(const std::vector<Eigen::Vector2d>& points_m);

}  // namespace parallax::sim
