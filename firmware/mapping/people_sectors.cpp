#include "firmware/mapping/people_sectors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace parallax::mapping {
namespace {

// Where a walking track is seen from the robot: the offset to its centre and the range to its
// disc's near edge (computed once per track, for every sector its disc overlaps).
struct WalkerSeen {
  double dx_m = 0.0;
  double dy_m = 0.0;
  double distance_m = 0.0;
  double range_m = 0.0;
};

// Calls visit(k, seen, track) for every sector k the disc of each walking track of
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
    const WalkerSeen seen{dx, dy, d, range};
    double bearing = std::atan2(dy, dx) - robot.yaw_rad;
    bearing = std::remainder(bearing, 2.0 * std::numbers::pi);
    const double half = d > r ? std::asin(r / d) : std::numbers::pi;
    for (std::size_t k = 0; k < kGridSectors; ++k) {
      // Sector k holds (edges[k+1], edges[k]]; the disc spans [bearing - half, bearing + half].
      if (bearing - half <= edges[k] && bearing + half > edges[k + 1]) visit(k, seen, t);
    }
  }
}

}  // namespace

void add_people_to_sectors(SectorRanges& sectors, const PersonTracker& tracker,
                           const GridPose& robot, const GridConfig& cfg, double min_speed_mps) {
  for_each_walker_in_sectors(tracker, robot, cfg, min_speed_mps,
                             [&](std::size_t k, const WalkerSeen& w, const Track&) {
                               sectors.nearest_m[k] = std::min(sectors.nearest_m[k], w.range_m);
                             });
}

void people_closing_speeds(std::array<double, kGridSectors>& closing_mps,
                           const PersonTracker& tracker, const GridPose& robot,
                           const GridConfig& cfg, double min_speed_mps) {
  closing_mps.fill(0.0);
  for_each_walker_in_sectors(
      tracker, robot, cfg, min_speed_mps, [&](std::size_t k, const WalkerSeen& w, const Track& t) {
        // The velocity's component toward the robot: −v · (p − robot) / |p − robot|.
        const double closing =
            -(t.vx_mps() * w.dx_m + t.vy_mps() * w.dy_m) / std::max(w.distance_m, 1e-6);
        if (std::isfinite(closing)) closing_mps[k] = std::max(closing_mps[k], closing);
      });
}

}  // namespace parallax::mapping
