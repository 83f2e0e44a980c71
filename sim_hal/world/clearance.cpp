#include "sim_hal/world/clearance.hpp"

#include <algorithm>
#include <array>

namespace parallax::sim {

Clearance wall_clearance(double size_x_m, double size_y_m, const Eigen::Vector2d& p_m,
                         double radius_m) {
  // Outside the arena these distances go negative, which reads as penetration.
  const std::array<double, 4> d{p_m.x(), size_x_m - p_m.x(), p_m.y(), size_y_m - p_m.y()};
  const std::array<Eigen::Vector2d, 4> nearest{
      Eigen::Vector2d(0.0, p_m.y()), Eigen::Vector2d(size_x_m, p_m.y()),
      Eigen::Vector2d(p_m.x(), 0.0), Eigen::Vector2d(p_m.x(), size_y_m)};
  const auto i = static_cast<std::size_t>(std::min_element(d.begin(), d.end()) - d.begin());
  Clearance c;
  c.distance_m = d[i] - radius_m;
  c.obstacle_id = 0;
  c.nearest_m = nearest[i];
  c.nearest_m.x() = std::clamp(c.nearest_m.x(), 0.0, size_x_m);
  c.nearest_m.y() = std::clamp(c.nearest_m.y(), 0.0, size_y_m);
  return c;
}

Clearance clearance_among(const std::vector<Footprint>& footprints, double size_x_m,
                          double size_y_m, const Eigen::Vector2d& p_m, double radius_m) {
  Clearance best = wall_clearance(size_x_m, size_y_m, p_m, radius_m);
  const Footprint* nearest = nullptr;
  for (const Footprint& f : footprints) {
    const double d = signed_distance_m(f, p_m) - radius_m;
    if (d < best.distance_m) {
      best.distance_m = d;
      nearest = &f;
    }
  }
  if (nearest != nullptr) {
    best.obstacle_id = nearest->obstacle_id;
    best.nearest_m = closest_point_m(*nearest, p_m);
  }
  return best;
}

Clearance clearance_at(const World& w, const Eigen::Vector2d& p_m, double t_s,
                       const RobotDisc& robot, Movers movers) {
  return clearance_among(robot_level_footprints(w, t_s, robot, movers), w.size_x_m, w.size_y_m, p_m,
                         robot.radius_m);
}

}  // namespace parallax::sim
