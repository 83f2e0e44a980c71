// parallax-sim --dump DIR: pictures of a world for people — the stereo pair, ground-truth
// depth, instances and boxes seen from the start and from points along the shortest path,
// and the top-down map with start, goal and the planner's path.
#pragma once

#include <string>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// Returns an error message, empty on success. Writes DIR/map.png and
// DIR/view<k>_{left,right,depth,instance,boxes}.png for `views` poses, seen through the
// camera of `robot` along the path planned for its footprint.
std::string dump_world(const World& w, const std::string& dir, int views = 3,
                       const config::RobotParams& robot = config::kDefaultRobot);

}  // namespace parallax::sim
