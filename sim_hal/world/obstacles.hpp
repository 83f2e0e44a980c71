// Builders for the three obstacle kinds, made of the vertical parts in world.hpp.
//
// A person is two legs, a torso, two arms and a head, sized and dressed by a style seed,
// so a crowd of persons looks like different people to the detector and the stereo
// matcher. The obstacle frame has x forward (the way the person faces) and y to their
// left; every part stands on or above the floor.
#pragma once

#include <cstdint>
#include <vector>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// A standing person at `position_m` facing `yaw_rad`. Height 1.55–1.90 m, build, shirt,
// trousers, skin tone and textures come from `style_seed`.
Obstacle make_person(int id, const Eigen::Vector2d& position_m, double yaw_rad,
                     std::uint64_t style_seed);

// A person walking the waypoints (forth and back) at speed_m_s. The obstacle's position
// and yaw are those at t = 0: the first waypoint, facing the second.
Obstacle make_walking_person(int id, const std::vector<Eigen::Vector2d>& waypoints_m,
                             double speed_m_s, std::uint64_t style_seed);

// A box standing on the floor; colour and texture (cardboard, crate, plastic) from the seed.
Obstacle make_box(int id, const Eigen::Vector2d& position_m, double yaw_rad,
                  const Eigen::Vector2d& half_extent_m, double height_m, std::uint64_t style_seed);

// A round pillar standing on the floor; colour and texture (concrete, paint) from the seed.
Obstacle make_pillar(int id, const Eigen::Vector2d& position_m, double radius_m, double height_m,
                     std::uint64_t style_seed);

// Radius of a circle about the obstacle's origin that holds the footprints of all its
// parts (used to keep generated obstacles apart and away from start and goal).
double bounding_radius_m(const Obstacle& o);

// Smallest id > 0 not used by any obstacle of `w` (max id + 1).
int next_obstacle_id(const World& w);

}  // namespace parallax::sim
