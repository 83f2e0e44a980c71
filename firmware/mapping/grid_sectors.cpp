// The grid's distance queries: the nearest occupied cell per sector around the robot
// (sectors()) and around a point (nearest_occupied_m()).
//
// Sector extraction
// Exact over the cells, not sampled by rays: every window cell within sector_max_range_m
// of the robot (a square of side 2·range, clipped to the window) is tested for occupancy;
// only occupied cells pay for a range and a bearing. Range is from the axle centre to the
// cell centre (at most res·√2 / 2 beyond the surface the cell holds), bearing relative to
// the heading; a cell belongs to the sector holding its centre's bearing.
#include <algorithm>
#include <cmath>

#include "firmware/mapping/occupancy_grid.hpp"

namespace parallax::mapping {

namespace {
constexpr int kN = kGridSideCells;
constexpr int kChunk = 32;
}  // namespace

double OccupancyGrid::sector_centre_rad(std::size_t k) const {
  const std::size_t i = std::min(k, kGridSectors - 1);
  return 0.5 * (cfg_.sector_edges_rad[i] + cfg_.sector_edges_rad[i + 1]);
}

SectorRanges OccupancyGrid::sectors(const GridPose& robot) const {
  SectorRanges out;
  const double range = cfg_.sector_max_range_m;
  out.nearest_m.fill(range);
  int rlx = 0;
  int rly = 0;
  if (!std::isfinite(robot.yaw_rad) || !local_of(robot.x_m, robot.y_m, rlx, rly)) {
    ++counters_.pose_outside_grid;
    return out;
  }
  out.valid = true;
  const double range2 = range * range;
  const int reach = static_cast<int>(std::ceil(range / res_)) + 1;
  const int lx0 = std::max(rlx - reach, 0);
  const int lx1 = std::min(rlx + reach, kN - 1);
  const int ly0 = std::max(rly - reach, 0);
  const int ly1 = std::min(rly + reach, kN - 1);
  const double c = std::cos(robot.yaw_rad);
  const double s = std::sin(robot.yaw_rad);
  const auto& edges = cfg_.sector_edges_rad;
  const auto occ = static_cast<std::int8_t>(occ_q_);
  // One occupied cell: its range and sector.
  auto consider = [&](int lx, double dy) {
    const double dx = (ox_ + lx + 0.5) * res_ - robot.x_m;
    const double r2 = dx * dx + dy * dy;
    if (r2 > range2) return;
    const double bearing = std::atan2(-s * dx + c * dy, c * dx + s * dy);
    if (!(bearing <= edges[0]) || !(bearing > edges[kGridSectors])) return;
    std::size_t k = 0;
    while (k + 1 < kGridSectors && !(bearing > edges[k + 1]))
      ++k;
    const double r = std::sqrt(r2);
    if (r < out.nearest_m[k]) out.nearest_m[k] = r;
  };
  for (int ly = ly0; ly <= ly1; ++ly) {
    const double dy = (oy_ + ly + 0.5) * res_ - robot.y_m;
    if (dy * dy > range2) continue;
    int row = ly + oy_slot_;
    if (row >= kN) row -= kN;
    const std::int8_t* cells =
        &logodds_[static_cast<std::size_t>(row) * static_cast<std::size_t>(kN)];
    // The row's cells lx0..lx1 are one or two contiguous runs of storage (the window wraps).
    int lx = lx0;
    while (lx <= lx1) {
      int col = lx + ox_slot_;
      if (col >= kN) col -= kN;
      const int run = std::min(lx1 - lx + 1, kN - col);
      const std::int8_t* p = cells + col;
      int j = 0;
      // Most cells are not occupied: skip chunks whose maximum (a vectorised reduction)
      // is below the threshold.
      for (; j + kChunk <= run; j += kChunk) {
        std::int8_t m = p[j];
        for (int q = 1; q < kChunk; ++q)
          m = std::max(m, p[j + q]);
        if (m < occ) continue;
        for (int q = 0; q < kChunk; ++q)
          if (p[j + q] >= occ) consider(lx + j + q, dy);
      }
      for (; j < run; ++j)
        if (p[j] >= occ) consider(lx + j, dy);
      lx += run;
    }
  }
  return out;
}

double OccupancyGrid::nearest_occupied_m(double x_m, double y_m, double radius_m) const {
  const double radius =
      std::clamp(std::isfinite(radius_m) ? radius_m : 0.0, 0.0, kMaxClearanceRadius_m);
  int plx = 0;
  int ply = 0;
  if (!local_of(x_m, y_m, plx, ply)) return radius;
  const int reach = static_cast<int>(std::ceil(radius / res_)) + 1;
  const int lx0 = std::max(plx - reach, 0);
  const int lx1 = std::min(plx + reach, kN - 1);
  const int ly0 = std::max(ply - reach, 0);
  const int ly1 = std::min(ply + reach, kN - 1);
  const auto occ = static_cast<std::int8_t>(occ_q_);
  double best2 = radius * radius;
  for (int ly = ly0; ly <= ly1; ++ly) {
    const double dy = (oy_ + ly + 0.5) * res_ - y_m;
    if (dy * dy > best2) continue;
    for (int lx = lx0; lx <= lx1; ++lx) {
      if (logodds_[static_cast<std::size_t>(slot(lx, ly))] < occ) continue;
      const double dx = (ox_ + lx + 0.5) * res_ - x_m;
      best2 = std::min(best2, dx * dx + dy * dy);
    }
  }
  return std::sqrt(best2);
}

}  // namespace parallax::mapping
