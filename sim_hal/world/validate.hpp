// Whether a world can be used for an episode: consistent fields, start and goal inside
// the arena and collision-free, walkers' paths clear of both, and a collision-free path
// for the robot's footprint from start to goal (grid_planner.hpp).
#pragma once

#include <string>

#include "sim_hal/world/grid_planner.hpp"

namespace parallax::sim {

struct Validation {
  bool ok = false;
  std::string error;  // first problem found; empty when ok
  PlanResult plan;    // the shortest path when ok (useful for maps and success metrics)
};

Validation validate_world(const World& w, const PlannerOptions& options = {});

}  // namespace parallax::sim
