#include "sim_hal/render/lighting.hpp"

#include <cmath>
#include <numbers>

#include "sim_hal/render/hash.hpp"

namespace parallax::sim {

Lighting Lighting::for_world(const World& w) {
  const std::uint64_t h = mix64(w.seed ^ 0x11647ULL);
  const double azimuth = 2.0 * std::numbers::pi * unit_float(static_cast<std::uint32_t>(h));
  // Elevation 35°..65°: a light high enough to light the floor, low enough to shade sides.
  const double elevation =
      (35.0 + 30.0 * unit_float(static_cast<std::uint32_t>(h >> 32))) * std::numbers::pi / 180.0;
  Lighting l;
  l.to_light_x = std::cos(elevation) * std::cos(azimuth);
  l.to_light_y = std::cos(elevation) * std::sin(azimuth);
  l.to_light_z = std::sin(elevation);
  l.level = static_cast<float>(w.light_level);
  return l;
}

}  // namespace parallax::sim
