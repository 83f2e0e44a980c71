// Shared helpers of the mapping tests: a grid on the heap (it holds about 160 KB of
// arrays) and the camera frames the tests feed it.
#pragma once

#include <cmath>
#include <memory>

#include "firmware/mapping/occupancy_grid.hpp"

namespace parallax::mapping::test {

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

inline std::unique_ptr<OccupancyGrid> make_grid(const GridConfig& c = {}) {
  return std::make_unique<OccupancyGrid>(c);
}

// Every full-resolution column of the default camera reads depth_m (0 = nothing seen).
inline void add_uniform_band(OccupancyGrid& g, double depth_m) {
  for (int u = 0; u < g.config().image_width_px; ++u)
    (void)g.add_band_column(u, u, depth_m);
}

// The default robot's camera sees depth_m over the whole image: the dense band's 2-px
// columns (0 = nothing seen), nothing else.
inline CameraReadings wall_ahead(double depth_m) {
  CameraReadings r;
  for (int u = 0; u < config::kDefaultRobot.camera.width_px; u += 2)
    r.add_band(static_cast<float>(u), static_cast<float>(u + 1), static_cast<float>(depth_m));
  return r;
}

// One frame: a band reading band_m everywhere (< 0: no band) and one box.
inline void frame(OccupancyGrid& g, const GridPose& pose, double t_s, double band_m,
                  double box_left_px = -1.0, double box_right_px = -1.0, double box_m = 0.0) {
  g.begin_frame();
  if (band_m >= 0.0) add_uniform_band(g, band_m);
  if (box_m > 0.0) (void)g.add_box(box_left_px, box_right_px, box_m);
  g.integrate(pose, t_s);
}

// A pose whose camera looks straight at world point (x_m, y_m) from distance_m (the eye
// mount_forward_m ahead of the axle).
inline GridPose facing(double x_m, double y_m, double yaw_rad, double distance_m,
                       double mount_forward_m) {
  const double back = distance_m + mount_forward_m;
  return {x_m - back * std::cos(yaw_rad), y_m - back * std::sin(yaw_rad), yaw_rad};
}

}  // namespace parallax::mapping::test
