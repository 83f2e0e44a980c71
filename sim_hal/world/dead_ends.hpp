// Dead ends of a world, measured on the planner's grid of the robot centre's free space.
//
// Progress is the distance along the start-to-goal direction (capped at the goal's). A free cell's
// *retreat* is how far the robot must move back against that direction, at the least, on its way
// from the cell to the goal: its progress minus the best, over all grid paths to the goal, of the
// lowest progress on the path (a bottleneck search from the goal). In open ground or beside a wall
// that can be skirted the retreat is 0; inside a pocket that is closed at its far end it is about
// the pocket's depth. A dead end is a connected region (8- neighbours) of cells reachable from the
// goal whose retreat is at least min_retreat_m.
#pragma once

#include <vector>

#include "sim_hal/world/grid_planner.hpp"

namespace parallax::sim {

struct DeadEnd {
  Eigen::Vector2d deepest_m{0, 0};  // the cell with the largest retreat
  double retreat_m = 0.0;           // its retreat
  int cells = 0;
};

struct DeadEnds {
  std::vector<DeadEnd> pockets;
  double max_retreat_m = 0.0;  // over every cell reachable from the goal
};

DeadEnds find_dead_ends(const World& w, double min_retreat_m = 0.5,
                        const PlannerOptions& options = {});

}  // namespace parallax::sim
