// Where a walking person's motion changes direction, so that collision code can treat the
// walk as a sequence of straight, constant-heading pieces (each solvable in closed form).
#pragma once

#include <vector>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// Sorted times in the open interval (t0_s, t1_s) at which the obstacle reaches a waypoint
// or turns back (see obstacle_pose_at); for a stepped reactive walker, its track's step
// times. Between two consecutive times the obstacle moves along a straight line at
// constant speed with constant yaw. Empty for static obstacles.
std::vector<double> walk_breakpoints_s(const Obstacle& o, double t0_s, double t1_s);

// Length of the waypoint polyline (one way).
double walk_length_m(const Obstacle& o);

}  // namespace parallax::sim
