// The world at one instant, flattened for ray casting: every obstacle part in world
// coordinates with its trigonometry, surface style and owner, plus the room (floor, four
// walls), the lighting and their shading factors. Rebuilt each frame into reused storage.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sim_hal/render/lighting.hpp"
#include "sim_hal/render/surface_style.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

struct PreparedPart {
  Part::Shape shape = Part::Shape::kCylinder;
  double cx_m = 0.0;  // footprint centre, world frame
  double cy_m = 0.0;
  double cos_yaw = 1.0;  // box axes in the world frame
  double sin_yaw = 0.0;
  double radius_m = 0.0;
  double hx_m = 0.0;
  double hy_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  int slot = 0;  // index of its obstacle in World::obstacles
  std::uint16_t instance = 0;
  SurfaceStyle style{};
};

struct ObstacleSlot {
  int id = 0;
  ObstacleKind kind = ObstacleKind::kBox;
};

// Walls by index: 0 west (x = 0), 1 east (x = size_x), 2 south (y = 0), 3 north (y = size_y).
struct PreparedScene {
  std::vector<PreparedPart> parts;  // grouped by slot, in World order
  std::vector<ObstacleSlot> slots;
  double size_x_m = 0.0;
  double size_y_m = 0.0;
  double wall_height_m = 0.0;
  SurfaceStyle floor{};
  std::array<SurfaceStyle, 4> walls{};
  Lighting light{};
  float floor_shade = 1.0f;
  std::array<float, 4> wall_shade{};
  float top_shade = 1.0f;     // horizontal part faces looking up
  float bottom_shade = 1.0f;  // ... and down

  void prepare(const World& w, double t_s);

 private:
  std::vector<PlacedPart> placed_;
};

}  // namespace parallax::sim
