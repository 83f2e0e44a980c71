// Scene lighting: one directional light (a seeded direction per world, like a window or a
// ceiling lamp off to one side) plus ambient light, scaled by World::light_level. Surfaces
// are Lambertian, so cylinders shade across their width and box faces differ from each
// other, which is what makes shapes readable in a grey image.
#pragma once

#include <algorithm>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

struct Lighting {
  double to_light_x = 0.0;  // unit vector towards the light
  double to_light_y = 0.0;
  double to_light_z = 1.0;
  float ambient = 0.45f;
  float diffuse = 0.55f;
  float level = 1.0f;

  static Lighting for_world(const World& w);

  // Brightness factor for a surface with unit normal n.
  [[nodiscard]] float shade(double nx, double ny, double nz) const {
    const double d = nx * to_light_x + ny * to_light_y + nz * to_light_z;
    return level * (ambient + diffuse * static_cast<float>(std::max(d, 0.0)));
  }
};

}  // namespace parallax::sim
