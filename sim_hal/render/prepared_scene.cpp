#include "sim_hal/render/prepared_scene.hpp"

#include <cassert>
#include <cmath>

namespace parallax::sim {

void PreparedScene::prepare(const World& w, double t_s) {
  size_x_m = w.size_x_m;
  size_y_m = w.size_y_m;
  wall_height_m = w.wall_height_m;
  light = Lighting::for_world(w);
  floor = floor_style(w.seed);
  for (int i = 0; i < 4; ++i)
    walls[static_cast<std::size_t>(i)] = wall_style(w.seed, i);
  // Inward normals: the camera is inside the room.
  wall_shade = {light.shade(1, 0, 0), light.shade(-1, 0, 0), light.shade(0, 1, 0),
                light.shade(0, -1, 0)};
  floor_shade = light.shade(0, 0, 1);
  top_shade = floor_shade;
  bottom_shade = light.shade(0, 0, -1);

  slots.clear();
  for (const Obstacle& o : w.obstacles)
    slots.push_back({o.id, o.kind});

  place_parts(w, t_s, placed_);
  parts.clear();
  std::size_t slot = 0;
  int part_index = 0;
  for (const PlacedPart& pp : placed_) {
    // place_parts keeps World order, so the owner is found by walking forward.
    if (slots[slot].id != pp.obstacle_id) {
      while (slot < slots.size() && slots[slot].id != pp.obstacle_id)
        ++slot;
      part_index = 0;
    }
    assert(slot < slots.size());
    assert(pp.obstacle_id > 0 && pp.obstacle_id <= 0xffff);
    const Part& part = *pp.part;
    PreparedPart p;
    p.shape = part.shape;
    p.cx_m = pp.centre_m.x();
    p.cy_m = pp.centre_m.y();
    p.cos_yaw = std::cos(pp.yaw_rad);
    p.sin_yaw = std::sin(pp.yaw_rad);
    p.radius_m = part.radius_m;
    p.hx_m = part.half_extent_m.x();
    p.hy_m = part.half_extent_m.y();
    p.z_min_m = part.z_min_m;
    p.z_max_m = part.z_max_m;
    p.slot = static_cast<int>(slot);
    p.instance = static_cast<std::uint16_t>(pp.obstacle_id);
    p.style = part_style(part, w.seed, pp.obstacle_id, part_index++);
    parts.push_back(p);
  }
}

}  // namespace parallax::sim
