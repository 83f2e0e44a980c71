#include "sim_hal/world/footprint.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace parallax::sim {

bool can_touch_robot(const Part& p, double robot_height_m) {
  return p.z_min_m < robot_height_m && p.z_max_m > 0.0;
}

Footprint footprint_of(const PlacedPart& p) {
  Footprint f;
  f.shape = p.part->shape;
  f.centre_m = p.centre_m;
  f.radius_m = p.part->radius_m;
  f.half_extent_m = p.part->half_extent_m;
  f.yaw_rad = p.yaw_rad;
  f.obstacle_id = p.obstacle_id;
  f.kind = p.kind;
  f.part = p.part;
  return f;
}

double signed_distance_m(const Footprint& f, const Eigen::Vector2d& p_m) {
  if (f.shape == Part::Shape::kCylinder) return (p_m - f.centre_m).norm() - f.radius_m;
  const Eigen::Vector2d local = Eigen::Rotation2Dd(-f.yaw_rad) * (p_m - f.centre_m);
  const Eigen::Vector2d q = local.cwiseAbs() - f.half_extent_m;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(std::max(q.x(), q.y()), 0.0);
  return outside + inside;
}

Eigen::Vector2d closest_point_m(const Footprint& f, const Eigen::Vector2d& p_m) {
  if (f.shape == Part::Shape::kCylinder) {
    const Eigen::Vector2d d = p_m - f.centre_m;
    const double n = d.norm();
    // At the exact centre every boundary point is nearest; pick +x to stay defined.
    const Eigen::Vector2d dir = n > 0.0 ? Eigen::Vector2d(d / n) : Eigen::Vector2d(1, 0);
    return f.centre_m + f.radius_m * dir;
  }
  const Eigen::Rotation2Dd rot(f.yaw_rad);
  Eigen::Vector2d local = rot.inverse() * (p_m - f.centre_m);
  const Eigen::Vector2d& h = f.half_extent_m;
  if (std::abs(local.x()) <= h.x() && std::abs(local.y()) <= h.y()) {
    // Inside: push out through the nearest face.
    const double dx = h.x() - std::abs(local.x());
    const double dy = h.y() - std::abs(local.y());
    if (dx < dy) {
      local.x() = std::copysign(h.x(), local.x());
    } else {
      local.y() = std::copysign(h.y(), local.y());
    }
  } else {
    local = local.cwiseMax(-h).cwiseMin(h);
  }
  return f.centre_m + rot * local;
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> bounds_m(const Footprint& f) {
  Eigen::Vector2d half;
  if (f.shape == Part::Shape::kCylinder) {
    half = {f.radius_m, f.radius_m};
  } else {
    const double c = std::abs(std::cos(f.yaw_rad));
    const double s = std::abs(std::sin(f.yaw_rad));
    half = {c * f.half_extent_m.x() + s * f.half_extent_m.y(),
            s * f.half_extent_m.x() + c * f.half_extent_m.y()};
  }
  return {f.centre_m - half, f.centre_m + half};
}

std::vector<Footprint> robot_level_footprints(const World& w, double t_s, const RobotDisc& robot,
                                              Movers movers) {
  std::vector<Footprint> out;
  for (const Obstacle& o : w.obstacles) {
    if (movers == Movers::kExclude && o.moving()) continue;
    // Same transform as place_parts(), so the renderer and the collision code agree.
    const Pose2d pose = obstacle_pose_at(o, t_s);
    const Eigen::Rotation2Dd rot(pose.yaw_rad);
    const Eigen::Vector2d origin(pose.x_m, pose.y_m);
    for (const Part& p : o.parts) {
      if (!can_touch_robot(p, robot.height_m)) continue;
      PlacedPart pp;
      pp.part = &p;
      pp.obstacle_id = o.id;
      pp.kind = o.kind;
      pp.centre_m = origin + rot * p.centre_m;
      pp.yaw_rad = pose.yaw_rad + p.yaw_rad;
      out.push_back(footprint_of(pp));
    }
  }
  return out;
}

}  // namespace parallax::sim
