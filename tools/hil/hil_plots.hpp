// The pictures of one HIL mission: the map with the driven path, the shortest path and
// where the firmware saw obstacles; a strip of left-camera frames with the firmware's
// boxes and distances on them; and the end-to-end latency histogram.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sim_hal/world/map_image.hpp"
#include "sim_hal/world/world.hpp"
#include "tools/hil/grid_file.hpp"
#include "tools/hil/telemetry.hpp"

namespace parallax::hil {

// Where a detection is in the world: the box centre's bearing from the left camera and
// its stereo distance (depth along the optical axis), from the robot pose of the decision.
// Null when the record has no pose or the detection no distance.
std::optional<Eigen::Vector2d> project_detection(const TelemetryRecord& r,
                                                 const TelemetryDetection& d);

// The firmware's grid as a map layer. The firmware's odometry starts at the world's start
// pose (parallax-hil passes it as --start), so its odometry frame is the world frame up to
// odometry drift: the cells are placed as the sidecar says, unmoved.
sim::MapGridLayer grid_layer(const FirmwareGrid& grid);

// The firmware's tracked people of every decision that has them ("people") as a map layer:
// odometry frame taken as the world frame, as grid_layer does.
sim::MapTracksLayer tracks_layer(const std::vector<TelemetryRecord>& telemetry);

// Each function returns an error message, empty on success.
// The map: the world, the driven path, the firmware's detections; with `grid` (an
// occupancy-grid policy's files) the grid under the world; where the telemetry says a
// subgoal was active, the poses marked and the subgoals drawn (with a thin line from the
// pose every second of subgoal); where it has "people", the tracks with their velocities
// and predicted paths (tracks_layer).
std::string write_mission_map(const sim::World& world,
                              const std::vector<Eigen::Vector2d>& driven_path_m,
                              const std::vector<TelemetryRecord>& telemetry,
                              const std::string& title, const std::string& path,
                              const FirmwareGrid* grid = nullptr);

// frames_dir holds left_<counter>.png (parallax-sim --save-frames); at most max_frames,
// evenly spread over the run, in a grid of 4 columns. A frame whose decision had a subgoal
// shows its heading: a line at the subgoal's image column, or an arrow at the edge when it
// is outside the view, with its bearing and distance.
std::string write_frame_strip(const std::string& frames_dir,
                              const std::vector<TelemetryRecord>& telemetry, double camera_period_s,
                              const std::string& path, int max_frames = 8);

// The subgoal's heading on a left-camera tile scaled `scale` times (write_frame_strip's),
// when the record had a subgoal; nothing otherwise.
void draw_subgoal_heading(cv::Mat& tile, const TelemetryRecord& r, double scale);

// From the firmware report's end-to-end histogram bins if it has them, else from the
// telemetry's per-decision e2e_us. Without either, summaries ({name: {p50, p99, max}} in
// µs, e.g. the merged report's stages and end-to-end latency) are drawn as bars; the
// picture says which it shows, or that there was nothing.
std::string write_latency_histogram(const nlohmann::json& firmware_report,
                                    const std::vector<TelemetryRecord>& telemetry,
                                    const nlohmann::json& summaries, const std::string& path);

// Histogram bins [lo_us, hi_us, count] found in a statistics object, in any of the
// spellings the firmware may use ({"histogram": {"lower_us": [...], "upper_us": [...],
// "counts": [...]}}, {"bins": [[lo, hi, n], ...]}, {"bins": [{"lo_us", "hi_us",
// "count"}]}, or the same with _ns bounds). Empty when there are none.
struct HistogramBin {
  double lo_us = 0, hi_us = 0;
  double count = 0;
};
std::vector<HistogramBin> histogram_bins(const nlohmann::json& stat);

}  // namespace parallax::hil
