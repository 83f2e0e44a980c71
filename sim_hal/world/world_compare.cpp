#include "sim_hal/world/world_compare.hpp"

namespace parallax::sim {
namespace {

bool same(const Rgb& a, const Rgb& b) {
  return a.r == b.r && a.g == b.g && a.b == b.b;
}

std::string part_difference(const Part& a, const Part& b, const std::string& path) {
  if (a.shape != b.shape) return path + ".shape";
  if (a.name != b.name) return path + ".name";
  if (a.centre_m != b.centre_m) return path + ".centre_m";
  if (a.shape == Part::Shape::kCylinder && a.radius_m != b.radius_m) return path + ".radius_m";
  if (a.shape == Part::Shape::kBox && a.half_extent_m != b.half_extent_m) {
    return path + ".half_extent_m";
  }
  if (a.shape == Part::Shape::kBox && a.yaw_rad != b.yaw_rad) return path + ".yaw_rad";
  if (a.z_min_m != b.z_min_m) return path + ".z_min_m";
  if (a.z_max_m != b.z_max_m) return path + ".z_max_m";
  if (!same(a.colour, b.colour)) return path + ".colour";
  if (a.texture != b.texture) return path + ".texture";
  return {};
}

std::string obstacle_difference(const Obstacle& a, const Obstacle& b, const std::string& path) {
  if (a.id != b.id) return path + ".id";
  if (a.kind != b.kind) return path + ".kind";
  if (a.position_m != b.position_m) return path + ".position_m";
  if (a.yaw_rad != b.yaw_rad) return path + ".yaw_rad";
  if (a.speed_m_s != b.speed_m_s) return path + ".speed_m_s";
  if (a.walker != b.walker) return path + ".walker";
  if (a.waypoints_m.size() != b.waypoints_m.size()) return path + ".waypoints_m (count)";
  for (std::size_t k = 0; k < a.waypoints_m.size(); ++k) {
    if (a.waypoints_m[k] != b.waypoints_m[k])
      return path + ".waypoints_m[" + std::to_string(k) + "]";
  }
  if (a.parts.size() != b.parts.size()) return path + ".parts (count)";
  for (std::size_t k = 0; k < a.parts.size(); ++k) {
    std::string d =
        part_difference(a.parts[k], b.parts[k], path + ".parts[" + std::to_string(k) + "]");
    if (!d.empty()) return d;
  }
  return {};
}

}  // namespace

std::string first_difference(const World& a, const World& b) {
  if (a.name != b.name) return "name";
  if (a.size_x_m != b.size_x_m) return "size_x_m";
  if (a.size_y_m != b.size_y_m) return "size_y_m";
  if (a.wall_height_m != b.wall_height_m) return "wall_height_m";
  if (a.start.x_m != b.start.x_m) return "start.x_m";
  if (a.start.y_m != b.start.y_m) return "start.y_m";
  if (a.start.yaw_rad != b.start.yaw_rad) return "start.yaw_rad";
  if (a.goal_m != b.goal_m) return "goal_m";
  if (a.goal_radius_m != b.goal_radius_m) return "goal_radius_m";
  if (a.seed != b.seed) return "seed";
  if (a.light_level != b.light_level) return "light_level";
  if (a.obstacles.size() != b.obstacles.size()) return "obstacles (count)";
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    std::string d =
        obstacle_difference(a.obstacles[i], b.obstacles[i], "obstacles[" + std::to_string(i) + "]");
    if (!d.empty()) return d;
  }
  return {};
}

}  // namespace parallax::sim
