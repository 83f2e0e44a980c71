// Top-down map of a world as an image: arena and walls, obstacles (persons as their parts),
// the zone the robot's centre cannot enter, start, goal, the planner's shortest path, an
// optional driven path, a legend and a scale bar. For reports and for eyeballing worlds.
#pragma once

#include <Eigen/Core>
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

// People a tracker followed (the firmware's person tracker, from its telemetry), drawn over
// the world: per track a sparse trail of where it was, and every arrow_every_s (and at its
// last sample) its position with its sigma, a velocity arrow and the path it was predicted
// to take over predict_s at constant velocity (the shield's forecast). World frame, metres,
// m/s (the firmware's odometry frame is the world frame up to drift); clipped to the arena.
struct MapTrackSample {
  std::uint32_t id = 0;  // the tracker's track id
  double t_s = 0.0;      // the decision's time
  Eigen::Vector2d position_m{0, 0};
  Eigen::Vector2d velocity_m_s{0, 0};
  double sigma_m = 0.0;  // position standard deviation (larger axis)
  bool confirmed = false;
};

struct MapTracksLayer {
  std::vector<MapTrackSample> samples;  // any order; drawn per id in time order
  double predict_s = 1.0;               // the predicted path's look-ahead
  double arrow_every_s = 1.0;           // velocity arrows per track at most this often
  double trail_every_s = 0.2;           // trail dots per track at most this often
  // Arrows, predictions and sigma rings only where the track is this sure of its position: a
  // track coasting unseen keeps a velocity but its sigma grows past this within a second or
  // so, and its arrows would mostly show the motion model, not the person.
  double max_marked_sigma_m = 0.5;
  std::string label = "tracked person";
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
  MapTracksLayer tracks;  // no samples: none
};

// Rows in render_map's legend for this world and these options (the panel is 26 px a row,
// starting 90 px from the top; the scale bar 40 px below it), for callers that draw below it.
int map_legend_rows(const World& w, const MapImageOptions& options);

// BGR, 8 bit. Arena of S m is S * px_per_m pixels plus margins and a legend panel.
cv::Mat render_map(const World& w, const MapImageOptions& options = {});

// Renders and writes a PNG; returns an error message, empty on success.
std::string write_map_png(const World& w, const std::string& path,
                          const MapImageOptions& options = {});

}  // namespace parallax::sim
