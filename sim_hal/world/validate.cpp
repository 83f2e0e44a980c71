#include "sim_hal/world/validate.hpp"

#include <algorithm>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/obstacles.hpp"
#include "sim_hal/world/text_format.hpp"
#include "sim_hal/world/world_check.hpp"

namespace parallax::sim {
namespace {

double point_segment_distance_m(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double f = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + f * ab)).norm();
}

std::string check_end(const World& w, const char* what, const Eigen::Vector2d& p,
                      const RobotDisc& robot) {
  // Everyone where they are at t = 0 (a walker standing on the start counts).
  const Clearance c = clearance_at(w, p, 0.0, robot, Movers::kInclude);
  if (!(c.distance_m > 0.0)) {
    std::string s =
        std::string(what) + " " + fmt_point(p) + ": the " + fmt_m2(robot.radius_m) + " footprint ";
    if (c.obstacle_id == 0) {
      s += "touches or crosses a wall";
    } else {
      s += "touches or overlaps obstacle " + std::to_string(c.obstacle_id);
    }
    if (c.distance_m < 0.0) s += " (by " + fmt_num(-c.distance_m) + " m)";
    return s;
  }
  // A walker must never walk over the start or the goal: the robot waits there.
  for (const Obstacle& o : w.obstacles) {
    if (!o.moving()) continue;
    double d = 1e300;
    for (std::size_t k = 1; k < o.waypoints_m.size(); ++k) {
      d = std::min(d, point_segment_distance_m(p, o.waypoints_m[k - 1], o.waypoints_m[k]));
    }
    const double gap = d - bounding_radius_m(o) - robot.radius_m;
    if (gap <= 0.0) {
      return std::string(what) + " " + fmt_point(p) + ": on the walking path of obstacle " +
             std::to_string(o.id) + " (" + fmt_num(-gap) + " m too close)";
    }
  }
  return {};
}

}  // namespace

Validation validate_world(const World& w, const PlannerOptions& options) {
  Validation v;
  v.error = check_world(w);
  if (v.error.empty()) v.error = check_end(w, "start", {w.start.x_m, w.start.y_m}, options.robot);
  if (v.error.empty()) v.error = check_end(w, "goal", w.goal_m, options.robot);
  if (!v.error.empty()) return v;
  v.plan = plan_start_to_goal(w, options);
  if (!v.plan.feasible) {
    v.error = v.plan.message;
    return v;
  }
  v.ok = true;
  return v;
}

}  // namespace parallax::sim
