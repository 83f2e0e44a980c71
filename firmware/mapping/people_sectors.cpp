#include "firmware/mapping/people_sectors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace parallax::mapping {

void add_people_to_sectors(SectorRanges& sectors, const PersonTracker& tracker,
                           const GridPose& robot, const GridConfig& cfg, double min_speed_mps) {
  if (!std::isfinite(robot.x_m) || !std::isfinite(robot.y_m) || !std::isfinite(robot.yaw_rad))
    return;
  const double r = tracker.config().person_radius_m;  // sanitized: finite, > 0
  const auto& edges = cfg.sector_edges_rad;
  for (const Track& t : tracker.tracks()) {
    if (!t.walking(min_speed_mps)) continue;
    const double dx = t.x_m() - robot.x_m;
    const double dy = t.y_m() - robot.y_m;
    const double d = std::hypot(dx, dy);
    if (!std::isfinite(d)) continue;
    const double range = std::max(d - r, 0.0);
    if (range > cfg.sector_max_range_m) continue;
    double bearing = std::atan2(dy, dx) - robot.yaw_rad;
    bearing = std::remainder(bearing, 2.0 * std::numbers::pi);
    const double half = d > r ? std::asin(r / d) : std::numbers::pi;
    for (std::size_t k = 0; k < kGridSectors; ++k) {
      // Sector k holds (edges[k+1], edges[k]]; the disc spans [bearing - half, bearing + half].
      if (bearing - half <= edges[k] && bearing + half > edges[k + 1])
        sectors.nearest_m[k] = std::min(sectors.nearest_m[k], range);
    }
  }
}

}  // namespace parallax::mapping
