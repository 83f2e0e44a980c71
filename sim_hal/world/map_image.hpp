// Top-down map of a world as an image: arena and walls, obstacles (persons as their parts),
// the zone the robot's centre cannot enter, start, goal, the planner's shortest path, an
// optional driven path, a legend and a scale bar. For reports and for eyeballing worlds.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// An occupancy grid drawn on the floor, under the world (e.g. the firmware's map): cells of
// cell_m, cell (0, 0)'s lower-left corner at (min_x_m, min_y_m) in the world frame.
struct MapGridLayer {
  enum class Cell : std::int8_t { kFree = -1, kUnknown = 0, kOccupied = 1 };
  double min_x_m = 0.0;
  double min_y_m = 0.0;
  double cell_m = 0.05;
  int cols = 0;  // 0: no grid
  int rows = 0;
  std::vector<Cell> cells;     // row-major, row 0 the lowest y: cells[row * cols + col]
  std::string label = "grid";  // the legend's name for it
};

struct MapImageOptions {
  double px_per_m = 100.0;         // 10..400
  double t_s = 0.0;                // walking persons are drawn where they are at this time
  bool draw_shortest_path = true;  // runs the grid planner
  bool draw_no_go_zone = true;     // obstacles and walls grown by the footprint radius
  RobotDisc robot{};               // the robot drawn and planned for (SimRobot::disc())
  std::vector<Eigen::Vector2d> driven_path_m;  // e.g. the robot's trajectory; may be empty
  std::string title;                           // defaults to the world's name
  // Drawn inside the arena: free cells light, unknown ones grey, occupied ones dark (also
  // over the obstacles, half transparent, so that both show). cols == 0: none.
  MapGridLayer grid;
};

// BGR, 8 bit. Arena of S m is S * px_per_m pixels plus margins and a legend panel.
cv::Mat render_map(const World& w, const MapImageOptions& options = {});

// Renders and writes a PNG; returns an error message, empty on success.
std::string write_map_png(const World& w, const std::string& path,
                          const MapImageOptions& options = {});

}  // namespace parallax::sim
