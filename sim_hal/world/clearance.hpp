// Clearance of the robot's circle: how far it can move before touching something.
//
// Walls are the arena's border lines (their inner faces are at x = 0, x = size_x_m,
// y = 0, y = size_y_m). Obstacles count by their robot-level footprints (footprint.hpp).
#pragma once

#include <vector>

#include "sim_hal/world/footprint.hpp"

namespace parallax::sim {

struct Clearance {
  // From the robot's circle to the nearest part or wall; negative = penetration depth.
  double distance_m = 0.0;
  int obstacle_id = 0;              // 0 when the nearest thing is a wall
  Eigen::Vector2d nearest_m{0, 0};  // the nearest point of that part or wall
};

// Clearance of a circle of radius_m centred at p_m among already placed footprints.
Clearance clearance_among(const std::vector<Footprint>& footprints, double size_x_m,
                          double size_y_m, const Eigen::Vector2d& p_m, double radius_m);

// Clearance of the robot centred at p_m at time t_s (walking persons where they are then).
Clearance clearance_at(const World& w, const Eigen::Vector2d& p_m, double t_s = 0.0,
                       const RobotDisc& robot = {}, Movers movers = Movers::kInclude);

// Clearance to the walls alone (robot-centre distance to the nearest border minus radius).
Clearance wall_clearance(double size_x_m, double size_y_m, const Eigen::Vector2d& p_m,
                         double radius_m);

}  // namespace parallax::sim
