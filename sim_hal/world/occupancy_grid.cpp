#include "sim_hal/world/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>

#include "sim_hal/world/clearance.hpp"

namespace parallax::sim {

OccupancyGrid::OccupancyGrid(const std::vector<Footprint>& footprints, double size_x_m,
                             double size_y_m, double cell_m, double robot_radius_m)
    : cell_m_(cell_m), margin_m_(0.5 * std::sqrt(2.0) * cell_m) {
  nx_ = std::max(1, static_cast<int>(std::ceil(size_x_m / cell_m - 1e-9)));
  ny_ = std::max(1, static_cast<int>(std::ceil(size_y_m / cell_m - 1e-9)));
  blocked_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 0);
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      const Cell c{ix, iy};
      const double d = wall_clearance(size_x_m, size_y_m, centre_m(c), robot_radius_m).distance_m;
      if (d < margin_m_) blocked_[index(c)] = 1;
    }
  }
  // Each footprint only affects cells within its bounds grown by radius + margin, so
  // rasterise it there instead of testing every cell against every part.
  const double reach_m = robot_radius_m + margin_m_;
  for (const Footprint& f : footprints) {
    const auto [lo, hi] = bounds_m(f);
    const Cell c0 = cell_of(lo - Eigen::Vector2d::Constant(reach_m));
    const Cell c1 = cell_of(hi + Eigen::Vector2d::Constant(reach_m));
    for (int iy = std::max(c0.iy, 0); iy <= std::min(c1.iy, ny_ - 1); ++iy) {
      for (int ix = std::max(c0.ix, 0); ix <= std::min(c1.ix, nx_ - 1); ++ix) {
        const Cell c{ix, iy};
        if (blocked_[index(c)] != 0) continue;
        if (signed_distance_m(f, centre_m(c)) - robot_radius_m < margin_m_) blocked_[index(c)] = 1;
      }
    }
  }
}

Cell OccupancyGrid::cell_of(const Eigen::Vector2d& p_m) const {
  // Clamp to one cell beyond the grid before converting, so far-away or non-finite
  // points cannot overflow the int conversion.
  auto to_index = [&](double v_m, int n) {
    const double i = std::floor(v_m / cell_m_);
    if (!(i >= -1.0)) return -1;
    return static_cast<int>(std::min(i, static_cast<double>(n)));
  };
  return {to_index(p_m.x(), nx_), to_index(p_m.y(), ny_)};
}

std::size_t OccupancyGrid::blocked_count() const {
  return static_cast<std::size_t>(std::count(blocked_.begin(), blocked_.end(), 1));
}

}  // namespace parallax::sim
