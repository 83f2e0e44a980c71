// Small hand-made worlds shared by the world tests.
#pragma once

#include "sim_hal/world/obstacles.hpp"

namespace parallax::sim::test {

// An empty arena with the start and goal given.
inline World empty_world(double sx, double sy, Eigen::Vector2d start, Eigen::Vector2d goal) {
  World w;
  w.name = "test";
  w.size_x_m = sx;
  w.size_y_m = sy;
  w.start = {start.x(), start.y(), 0.0};
  w.goal_m = goal;
  return w;
}

// A row of boxes across the whole arena at y = y_m: no way through for any robot.
inline World wall_of_boxes(double y_m) {
  World w = empty_world(6.0, 6.0, {0.5, 0.5}, {5.5, 5.5});
  for (int i = 0; i < 6; ++i) {
    w.obstacles.push_back(make_box(i + 1, {0.5 + i, y_m}, 0.0, {0.5, 0.15}, 0.8, 1));
  }
  return w;
}

}  // namespace parallax::sim::test
