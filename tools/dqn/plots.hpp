// PNG plots with OpenCV drawing: the average reward per episode (raw and rolling mean) and
// the learned path on the world's map (sim_hal/world/map_image.hpp).
#pragma once

#include <string>
#include <vector>

#include "sim_hal/world/world.hpp"

namespace parallax::dqn {

// Returns an error message, empty on success.
std::string write_reward_plot(const std::vector<double>& episode_rewards, int window,
                              const std::string& title, const std::string& path);

std::string write_path_map(const sim::World& w, const std::vector<Eigen::Vector2d>& path_m,
                           const std::string& title, const std::string& path);

}  // namespace parallax::dqn
