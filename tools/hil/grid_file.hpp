// The firmware's occupancy-grid files (parallax-fw --grid-dir; the format is
// firmware/mapping/grid_snapshot.hpp's and docs/occupancy-grid.md's "Seen" section): a PGM
// of the grid's log-odds and a JSON sidecar with its placement, read back for the
// mission's map pictures.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace parallax::hil {

enum class GridCell : std::int8_t { kFree = -1, kUnknown = 0, kOccupied = 1 };

struct FirmwareGrid {
  std::string stem;  // file name without .pgm / .json
  std::string kind;  // "end" | "snapshot"
  std::string frame;
  double t_s = 0.0;          // firmware clock of the last frame in it
  double mission_t_s = 0.0;  // since the mission's start
  double resolution_m = 0.05;
  double origin_x_m = 0.0;  // lower-left corner of cell (0, 0)
  double origin_y_m = 0.0;
  int width = 0;
  int height = 0;
  int occupied_units = 0;  // a cell is occupied at or above this, free below 0
  double logodds_unit_nats = 0.05;
  double pose[3] = {0, 0, 0};  // the robot then (odometry frame)
  // Log-odds units, row-major, row 0 the lowest y: units[iy * width + ix].
  std::vector<std::int8_t> units;

  [[nodiscard]] GridCell cell(int ix, int iy) const;
};

// Reads DIR/STEM.json and the PGM it names; null (error set) when either is unreadable or
// they disagree.
std::optional<FirmwareGrid> read_grid_file(const std::string& json_path, std::string& error);

// Every grid in `dir` (*.json with format "parallax-grid 1"), the snapshots in time order,
// then the end. Empty when there is none (no grid policy, or no directory).
std::vector<FirmwareGrid> read_grid_dir(const std::string& dir);

}  // namespace parallax::hil
