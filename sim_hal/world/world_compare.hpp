// Exact comparison of two worlds, reporting the first field that differs (for tests of
// file round trips and of generator determinism, where "not equal" alone is no help).
#pragma once

#include <string>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// Empty if the worlds are equal, else the path of the first differing field, e.g.
// "obstacles[2].parts[0].colour". Doubles are compared exactly. Fields a shape does not
// use (a cylinder's half_extent_m and yaw_rad, a box's radius_m) are not compared.
std::string first_difference(const World& a, const World& b);

}  // namespace parallax::sim
