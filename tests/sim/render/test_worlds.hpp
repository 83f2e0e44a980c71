// Hand-built worlds for the renderer's tests and benchmark (the real world builders live in
// sim_hal/world; these only use world.hpp's types so the tests do not depend on them).
#pragma once

#include "sim_hal/world/world.hpp"

namespace parallax::sim::test {

// Empty room size_x × size_y with walls `wall_h` high.
World empty_room(double size_x_m, double size_y_m, double wall_h_m = 1.0, std::uint64_t seed = 1);

Part cylinder(const char* name, double x_m, double y_m, double r_m, double z0_m, double z1_m,
              Rgb colour, Texture t);
Part box(const char* name, double x_m, double y_m, double hx_m, double hy_m, double yaw_rad,
         double z0_m, double z1_m, Rgb colour, Texture t);

// A standing person facing +x in its frame: two legs, hips, torso, two arms, neck, head and
// hair (9 parts, 1.78 m tall).
Obstacle person(int id, double x_m, double y_m, double yaw_rad, Rgb shirt, Rgb trousers);
Obstacle crate(int id, double x_m, double y_m, double yaw_rad, double hx_m, double hy_m,
               double height_m);
Obstacle pillar(int id, double x_m, double y_m, double r_m, double height_m);

// The benchmark's "realistic" scene: a 6×6 m room, 4 persons, 2 stacked-box piles and 2
// pillars with bases and capitals: 8 obstacles, 60 parts.
World busy_room(std::uint64_t seed = 7);
// A small scene to look at: a room with 3 persons, a box and a pillar.
World demo_room(std::uint64_t seed = 3);

}  // namespace parallax::sim::test
