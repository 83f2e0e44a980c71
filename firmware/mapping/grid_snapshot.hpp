// Copies of the occupancy grid as the firmware held it, for the mission's map pictures
// (docs/occupancy-grid.md, "Seen"): a few snapshots taken during the mission into storage
// fixed at construction, and the writer of the grid files (PGM + JSON sidecar) used once
// the mission is over.
//
// Taking a snapshot is one copy of the window's int8 log-odds (OccupancyGrid::
// copy_window_units, kGridCells bytes, two memcpy per row) plus its placement; it runs on
// the perception task between frames, never allocates and never fails for a finite time.
// Writing the files allocates nothing either but does I/O: call it after the run.
//
// Frames and units: the grid's odometry frame (occupancy_grid.hpp), metres, seconds on the
// firmware clock.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/mapping/occupancy_grid.hpp"

namespace parallax::mapping {

// At most this many snapshots per mission (with the default 10 s cadence: 160 s).
inline constexpr std::size_t kMaxGridSnapshots = 16;
// Cadence bounds (s) for GridSnapshots.
inline constexpr double kMinGridSnapshotEvery_s = 1.0;
inline constexpr double kMaxGridSnapshotEvery_s = 3600.0;

// One copy of the grid window.
struct GridSnapshot {
  double t_s = 0.0;  // capture time of the last frame integrated (firmware clock)
  GridPose pose{};   // the robot's pose at that frame (odometry frame)
  int origin_ix = 0;
  int origin_iy = 0;  // world cell index of window cell (0, 0), the lower-left one
  double resolution_m = 0.05;
  int occupied_units = 0;  // OccupancyGrid::occupied_units()
  // Log-odds in units of kLogOddsUnit, row-major: units[ly * kGridSideCells + lx], ly = 0
  // the lowest y.
  std::array<std::int8_t, kGridCells> units{};
};

// Fills `out` from `grid` (t_s and pose as given). False when the copy was refused.
bool take_grid_snapshot(const OccupancyGrid& grid, double t_s, const GridPose& pose,
                        GridSnapshot& out);

// Snapshots about every every_s seconds of frame time: the first every_s after the first
// frame seen, the next every_s after the previous one was taken. Holds kMaxGridSnapshots;
// later ones are counted as missed. About 640 KB: construct once, at init.
class GridSnapshots {
 public:
  // every_s ≤ 0 or not finite turns the snapshots off; others are clamped to
  // [kMinGridSnapshotEvery_s, kMaxGridSnapshotEvery_s] (file names count whole seconds).
  explicit GridSnapshots(double every_s);

  // After a frame was integrated into `grid` at t_s: takes a snapshot if one is due.
  // True when it took one. A time that is not finite is ignored.
  bool after_frame(const OccupancyGrid& grid, double t_s, const GridPose& pose);

  [[nodiscard]] bool enabled() const { return every_s_ > 0.0; }
  [[nodiscard]] double every_s() const { return every_s_; }
  [[nodiscard]] std::size_t count() const { return count_; }
  [[nodiscard]] const GridSnapshot& at(std::size_t i) const { return shots_[i]; }
  // Snapshots that were due when the storage was full.
  [[nodiscard]] std::uint32_t missed() const { return missed_; }

 private:
  double every_s_ = 0.0;
  bool started_ = false;
  double next_due_s_ = 0.0;
  std::size_t count_ = 0;
  std::uint32_t missed_ = 0;
  std::array<GridSnapshot, kMaxGridSnapshots> shots_{};
};

// The grid files of one snapshot: DIR/STEM.pgm and DIR/STEM.json.
//   STEM.pgm   binary PGM (P5), kGridSideCells square, maxval 255; pixel = units + 128
//              (lossless: 128 is log-odds 0, unknown), the top row is the highest y (north
//              up, as a map is viewed): pixel (col c, row r) is window cell
//              (lx = c, ly = side − 1 − r).
//   STEM.json  the sidecar: placement, resolution, frame, times, thresholds and pose.
// mission_start_s is the firmware clock at the mission's start (the sidecar's mission_t_s
// is t_s minus it); kind is "end" or "snapshot". False when a file cannot be written.
bool write_grid_files(const char* dir, const char* stem, const GridSnapshot& s,
                      double mission_start_s, const char* kind);

}  // namespace parallax::mapping
