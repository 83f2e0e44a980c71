// Caller-owned output of one stereo render: the two 8-bit grey images and the left view's
// ground truth. Sized once (resize), then reused frame after frame without allocating.
//
// Ground-truth conventions (left view only):
// - depth_m: Z along the optical axis in metres, per pixel; kNoHitDepth (+inf) where the
//   ray leaves the room over the walls ("sky"). Every other pixel sees floor, wall or an
//   obstacle and has a finite, positive depth.
// - instance: 0 for floor, walls and sky; otherwise the id of the obstacle seen there
//   (World ids must be in 1..65535).
// - obstacles: one entry per obstacle with at least one visible pixel, in World order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "sim_hal/world/world.hpp"

namespace parallax::sim {

inline constexpr float kNoHitDepth = std::numeric_limits<float>::infinity();

// Inclusive pixel bounds.
struct PixelBox {
  int x_min = 0;
  int y_min = 0;
  int x_max = -1;
  int y_max = -1;
  [[nodiscard]] int width_px() const { return x_max - x_min + 1; }
  [[nodiscard]] int height_px() const { return y_max - y_min + 1; }
};

struct ObstacleTruth {
  int id = 0;
  ObstacleKind kind = ObstacleKind::kBox;
  PixelBox box{};         // tight box of the visible pixels
  int visible_px = 0;     // pixels whose instance is this obstacle
  int unoccluded_px = 0;  // pixels it would cover if no other obstacle stood in front
  // visible_px / unoccluded_px: 1 = nothing in front, 0.5 = half hidden by other
  // obstacles. Both counts are inside the image, so being cut by the image border does
  // not lower it (touches_border tells that). Self-occlusion (an arm in front of the
  // torso) does not count as occlusion.
  double visible_fraction = 0.0;
  float nearest_depth_m = kNoHitDepth;  // smallest depth among its visible pixels
  bool touches_border = false;          // box reaches the image edge: may be truncated
};

struct RenderTarget {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> left;
  std::vector<std::uint8_t> right;
  std::vector<float> depth_m;
  std::vector<std::uint16_t> instance;
  std::vector<ObstacleTruth> obstacles;

  // Allocates for w×h images and up to `max_obstacles` truth entries (more still work but
  // then allocate).
  void resize(int w, int h, std::size_t max_obstacles = 64);

  [[nodiscard]] std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_px) +
           static_cast<std::size_t>(x);
  }
  [[nodiscard]] const ObstacleTruth* find(int id) const;
};

}  // namespace parallax::sim
