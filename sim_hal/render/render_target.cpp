#include "sim_hal/render/render_target.hpp"

namespace parallax::sim {

void RenderTarget::resize(int w, int h, std::size_t max_obstacles) {
  width_px = w;
  height_px = h;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  left.assign(n, 0);
  right.assign(n, 0);
  depth_m.assign(n, kNoHitDepth);
  instance.assign(n, 0);
  obstacles.clear();
  obstacles.reserve(max_obstacles);
}

const ObstacleTruth* RenderTarget::find(int id) const {
  for (const ObstacleTruth& o : obstacles) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

}  // namespace parallax::sim
