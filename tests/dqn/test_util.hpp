// Shared fixtures of the tools/dqn tests: the worlds several tests drive in and the shipped
// models the rendered observation source loads.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "sim_hal/world/obstacles.hpp"
#include "sim_hal/world/world.hpp"
#include "tools/dqn/rendered_observation.hpp"

namespace parallax::dqn::test {

// A 10 × 10 m room with nothing in it; start (1, 5) facing east, goal (9, 5).
inline sim::World empty_world() {
  sim::World w;
  w.name = "empty";
  w.size_x_m = 10;
  w.size_y_m = 10;
  w.start = {1, 5, 0};
  w.goal_m = {9, 5};
  return w;
}

// A 6 × 6 m room with a pillar (radius 0.15 m) at (3, 3), straight ahead of the start
// (1, 3) facing east; goal (5, 3).
inline sim::World room_with_pillar() {
  sim::World w;
  w.name = "pillar";
  w.size_x_m = 6;
  w.size_y_m = 6;
  w.start = {1, 3, 0};
  w.goal_m = {5, 3};
  w.obstacles.push_back(sim::make_pillar(1, {3, 3}, 0.15, 2.0, 1));
  return w;
}

// The detector and calibration in models/, loaded once per test program.
inline const RenderedModels& shipped_models() {
  static RenderedModels m;
  static const std::string error = m.load(PARALLAX_MODELS_DIR);
  EXPECT_EQ(error, "");
  return m;
}

}  // namespace parallax::dqn::test
