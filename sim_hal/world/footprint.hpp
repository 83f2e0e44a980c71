// Floor footprints of obstacle parts: what the robot's collision circle can touch.
//
// Every part is a vertical prism, so its footprint is a circle (cylinder) or an oriented
// rectangle (box). The robot is a cylinder of footprint radius and height from
// robot_params.hpp; a part whose bottom (z_min_m) is at or above the robot's top passes
// over it (a person's torso, arms and head), so only the parts below count.
#pragma once

#include <vector>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// The robot as the collision code sees it: a vertical cylinder standing on the floor.
struct RobotDisc {
  double radius_m = config::kDefaultRobot.chassis.footprint_radius_m;
  double height_m = config::kDefaultRobot.chassis.height_m;
};

// Whether walking persons take part (the planner plans around static obstacles only and
// lets the robot wait for walkers; the plant collides with everything).
enum class Movers : std::uint8_t { kInclude, kExclude };

struct Footprint {
  Part::Shape shape = Part::Shape::kCylinder;
  Eigen::Vector2d centre_m{0, 0};       // world frame
  double radius_m = 0.0;                // cylinder
  Eigen::Vector2d half_extent_m{0, 0};  // box, along its own axes
  double yaw_rad = 0.0;                 // box orientation in the world
  int obstacle_id = 0;
  ObstacleKind kind = ObstacleKind::kBox;
  const Part* part = nullptr;
};

// True if the part reaches below the robot's top, so the robot can run into it.
bool can_touch_robot(const Part& p, double robot_height_m);

Footprint footprint_of(const PlacedPart& p);

// Signed distance from a point to the footprint: > 0 outside, < 0 inside.
double signed_distance_m(const Footprint& f, const Eigen::Vector2d& p_m);

// The point of the footprint's boundary nearest to p_m.
Eigen::Vector2d closest_point_m(const Footprint& f, const Eigen::Vector2d& p_m);

// Axis-aligned bounds of the footprint: {min corner, max corner}.
std::pair<Eigen::Vector2d, Eigen::Vector2d> bounds_m(const Footprint& f);

// Footprints, at time t_s, of all parts the robot can touch.
std::vector<Footprint> robot_level_footprints(const World& w, double t_s, const RobotDisc& robot,
                                              Movers movers);

}  // namespace parallax::sim
