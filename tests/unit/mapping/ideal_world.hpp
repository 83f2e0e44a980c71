// An ideal stereo band in a world of posts (vertical cylinders): every image column's depth
// is the exact ray–circle intersection, as a perfect camera at the grid's eye mount would
// measure it. Shared by the mapping tests and the local-map benchmark.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "firmware/mapping/occupancy_grid.hpp"

namespace parallax::mapping::test {

struct Post {
  double x_m;
  double y_m;
  double r_m;
};

// Depth Z along the optical axis of the nearest post on the ray of column u, seen from the
// eye at (ex, ey) looking along yaw; 0: none within 8 m (the band's "nothing"). fx and cx:
// the focal length and the centre column, in pixels.
inline double ideal_depth(const std::vector<Post>& world, double ex, double ey, double yaw,
                          double u, double fx, double cx) {
  const double theta = std::atan((cx - u) / fx);
  const double dx = std::cos(yaw + theta);
  const double dy = std::sin(yaw + theta);
  double best = 8.0;
  for (const Post& c : world) {
    const double ox = ex - c.x_m;
    const double oy = ey - c.y_m;
    const double b = ox * dx + oy * dy;
    const double disc = b * b - (ox * ox + oy * oy - c.r_m * c.r_m);
    if (disc < 0.0) continue;
    const double s = -b - std::sqrt(disc);
    if (s > 0.0) best = std::min(best, s);
  }
  return best < 8.0 ? best * std::cos(theta) : 0.0;
}

// The ideal band of the camera of gc with the robot at p: column(u, depth_m) for every
// full-resolution column u, left to right.
template <typename Column>
void ideal_band(const std::vector<Post>& world, const GridConfig& gc, const GridPose& p,
                Column&& column) {
  const double fx = 0.5 * gc.image_width_px / std::tan(0.5 * gc.hfov_rad);
  const double cx = 0.5 * (gc.image_width_px - 1);
  const double ex = p.x_m + gc.mount_forward_m * std::cos(p.yaw_rad);
  const double ey = p.y_m + gc.mount_forward_m * std::sin(p.yaw_rad);
  for (int u = 0; u < gc.image_width_px; ++u)
    column(u, ideal_depth(world, ex, ey, p.yaw_rad, u, fx, cx));
}

}  // namespace parallax::mapping::test
