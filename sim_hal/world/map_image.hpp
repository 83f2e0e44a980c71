// Top-down map of a world as an image: arena and walls, obstacles (persons as their parts),
// the zone the robot's centre cannot enter, start, goal, the planner's shortest path, an
// optional driven path, a legend and a scale bar. For reports and for eyeballing worlds.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

struct MapImageOptions {
  double px_per_m = 100.0;         // 10..400
  double t_s = 0.0;                // walking persons are drawn where they are at this time
  bool draw_shortest_path = true;  // runs the grid planner
  bool draw_no_go_zone = true;     // obstacles and walls grown by the footprint radius
  RobotDisc robot{};               // the robot drawn and planned for (SimRobot::disc())
  std::vector<Eigen::Vector2d> driven_path_m;  // e.g. the robot's trajectory; may be empty
  std::string title;                           // defaults to the world's name
};

// BGR, 8 bit. Arena of S m is S * px_per_m pixels plus margins and a legend panel.
cv::Mat render_map(const World& w, const MapImageOptions& options = {});

// Renders and writes a PNG; returns an error message, empty on success.
std::string write_map_png(const World& w, const std::string& path,
                          const MapImageOptions& options = {});

}  // namespace parallax::sim
