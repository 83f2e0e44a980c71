#include "firmware/mapping/people_sectors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace parallax::mapping {
namespace {

// Calls visit(k, range_m, track) for every sector k the disc of each walking track of
// `tracker` overlaps in bearing, within the sectors' range, seen from `robot`.
template <typename Visit>
void for_each_walker_in_sectors(const PersonTracker& tracker, const GridPose& robot,
                                const GridConfig& cfg, double min_speed_mps, Visit&& visit) {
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
      if (bearing - half <= edges[k] && bearing + half > edges[k + 1]) visit(k, range, t);
    }
  }
}

}  // namespace

void add_people_to_sectors(SectorRanges& sectors, const PersonTracker& tracker,
                           const GridPose& robot, const GridConfig& cfg, double min_speed_mps) {
  for_each_walker_in_sectors(tracker, robot, cfg, min_speed_mps,
                             [&](std::size_t k, double range_m, const Track&) {
                               sectors.nearest_m[k] = std::min(sectors.nearest_m[k], range_m);
                             });
}

void people_closing_speeds(std::array<double, kGridSectors>& closing_mps,
                           const PersonTracker& tracker, const GridPose& robot,
                           const GridConfig& cfg, double min_speed_mps) {
  closing_mps.fill(0.0);
  for_each_walker_in_sectors(tracker, robot, cfg, min_speed_mps,
                             [&](std::size_t k, double, const Track& t) {
                               const double dx = t.x_m() - robot.x_m;
                               const double dy = t.y_m() - robot.y_m;
                               const double d = std::max(std::hypot(dx, dy), 1e-6);
                               // The velocity's component toward the robot: −v · (p − robot) / |p −
                               // robot|.
                               const double closing = -(t.vx_mps() * dx + t.vy_mps() * dy) / d;
                               if (std::isfinite(closing))
                                 closing_mps[k] = std::max(closing_mps[k], closing);
                             });
}

}  // namespace parallax::mapping
