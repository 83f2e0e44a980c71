// Occupancy grid of the robot centre's free space (configuration space).
//
// A cell is blocked when the robot, centred at the cell's centre, would be closer than
// half a cell diagonal to an obstacle part or a wall. That margin makes grid paths safe
// in continuous space: every point of a straight step between two free 8-neighbours lies
// within half a diagonal of one of them, and clearance changes at most 1 m per metre
// moved, so the step keeps clearance >= 0.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "sim_hal/world/footprint.hpp"

namespace parallax::sim {

struct Cell {
  int ix = 0;
  int iy = 0;
  bool operator==(const Cell&) const = default;
};

class OccupancyGrid {
 public:
  // Rasterises the robot-level footprints (see footprint.hpp) grown by the robot radius.
  OccupancyGrid(const std::vector<Footprint>& footprints, double size_x_m, double size_y_m,
                double cell_m, double robot_radius_m);

  [[nodiscard]] int nx() const { return nx_; }
  [[nodiscard]] int ny() const { return ny_; }
  [[nodiscard]] double cell_m() const { return cell_m_; }
  // Clearance a free cell's centre has at least.
  [[nodiscard]] double margin_m() const { return margin_m_; }
  [[nodiscard]] bool inside(const Cell& c) const {
    return c.ix >= 0 && c.iy >= 0 && c.ix < nx_ && c.iy < ny_;
  }
  [[nodiscard]] bool blocked(const Cell& c) const { return !inside(c) || blocked_[index(c)] != 0; }
  [[nodiscard]] std::size_t index(const Cell& c) const {
    return static_cast<std::size_t>(c.iy) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(c.ix);
  }
  [[nodiscard]] Eigen::Vector2d centre_m(const Cell& c) const {
    return {(c.ix + 0.5) * cell_m_, (c.iy + 0.5) * cell_m_};
  }
  // The cell holding p_m (may be outside the grid; check with inside()).
  [[nodiscard]] Cell cell_of(const Eigen::Vector2d& p_m) const;
  [[nodiscard]] std::size_t blocked_count() const;

 private:
  int nx_ = 0;
  int ny_ = 0;
  double cell_m_ = 0.05;
  double margin_m_ = 0.0;
  std::vector<std::uint8_t> blocked_;
};

}  // namespace parallax::sim
