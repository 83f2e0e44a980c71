// People rendered through the grid's camera model for the mapping tests: a person is a
// cylinder of radius kBodyRadius_m seen by the default robot's camera (its box columns and
// near-face depth, with pixel and stereo-like depth noise), posts are thinner cylinders in
// the dense band only. Used by person_tracker_test.cpp and people_forecast_test.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "firmware/config/robot_params.hpp"
#include "firmware/mapping/camera_readings.hpp"
#include "firmware/mapping/occupancy_grid.hpp"

namespace parallax::mapping::test {

constexpr double kBodyRadius_m = 0.2;
constexpr double kFrame_s = 0.1;  // the camera's 10 Hz

struct Person {
  double x_m;
  double y_m;
};

struct Camera {
  double w = config::kDefaultRobot.camera.width_px;
  double fx = 0.5 * w / std::tan(0.5 * config::kDefaultRobot.camera.hfov_rad);
  double cx = 0.5 * (w - 1.0);
  double mount = config::kDefaultRobot.camera.mount_forward_m;
};

// The person's centre in the eye frame (depth along the axis, left).
inline void eye_frame(const GridPose& robot, const Person& p, double& z, double& left) {
  const Camera cam;
  const double c = std::cos(robot.yaw_rad);
  const double s = std::sin(robot.yaw_rad);
  const double dx = p.x_m - robot.x_m;
  const double dy = p.y_m - robot.y_m;
  z = c * dx + s * dy - cam.mount;
  left = -s * dx + c * dy;
}

// A detector's box for `p`: its columns (clipped to the image) and near-face depth, when its
// centre is in the image. Noise: centre column sigma 1.5 px, depth sigma 0.01 + 0.01·Z².
inline bool person_box(const GridPose& robot, const Person& p, std::mt19937* rng, float& lo,
                       float& hi, float& depth) {
  const Camera cam;
  double z = 0.0;
  double left = 0.0;
  eye_frame(robot, p, z, left);
  if (z < 0.5) return false;
  double u = cam.cx - cam.fx * left / z;
  double face = z - kBodyRadius_m;
  if (rng != nullptr) {
    std::normal_distribution<double> n01(0.0, 1.0);
    u += 1.5 * n01(*rng);
    face += (0.01 + 0.01 * face * face) * n01(*rng);
  }
  if (u < 0.0 || u > cam.w - 1.0) return false;
  const double half = cam.fx * kBodyRadius_m / z;
  lo = static_cast<float>(std::max(u - half, 0.0));
  hi = static_cast<float>(std::min(u + half, cam.w - 1.0));
  depth = static_cast<float>(face);
  return true;
}

// Depth along the axis where the ray of column u meets the cylinder at (z, left); 0 if not.
inline double ray_depth(double u, double z, double left, double radius) {
  const Camera cam;
  const double a = (cam.cx - u) / cam.fx;  // left per metre of depth
  const double qa = 1.0 + a * a;
  const double qb = -2.0 * (z + a * left);
  const double qc = z * z + left * left - radius * radius;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return 0.0;
  const double d = (-qb - std::sqrt(disc)) / (2.0 * qa);
  return d > 0.0 ? d : 0.0;
}

// A frame: the dense band (160 columns of 2 px, 0 where nothing is within range) seeing the
// people and the static posts, and a person box per visible person (noisy when rng).
inline CameraReadings render(const GridPose& robot, const std::vector<Person>& people,
                             const std::vector<Person>& posts, std::mt19937* rng,
                             bool occlude_boxes = true) {
  const Camera cam;
  CameraReadings r;
  for (int u = 0; u < static_cast<int>(cam.w); u += 2) {
    double best = 0.0;
    auto see = [&](const Person& p, double radius) {
      double z = 0.0;
      double left = 0.0;
      eye_frame(robot, p, z, left);
      if (z <= 0.0) return;
      const double d = ray_depth(u + 0.5, z, left, radius);
      if (d > 0.0 && d < 5.0 && (best == 0.0 || d < best)) best = d;
    };
    for (const Person& p : people)
      see(p, kBodyRadius_m);
    for (const Person& p : posts)
      see(p, 0.1);
    r.add_band(static_cast<float>(u), static_cast<float>(u + 1), static_cast<float>(best));
  }
  struct Box {
    float lo, hi, depth;
  };
  std::vector<Box> boxes;
  for (const Person& p : people) {
    Box b{};
    if (person_box(robot, p, rng, b.lo, b.hi, b.depth)) boxes.push_back(b);
  }
  for (const Box& b : boxes) {
    bool hidden = false;
    for (const Box& o : boxes)
      if (occlude_boxes && o.depth < b.depth - 0.3F && o.lo <= b.hi && b.lo <= o.hi) hidden = true;
    if (!hidden) r.add_box(b.lo, b.hi, b.depth, BoxKind::kPerson);
  }
  return r;
}

}  // namespace parallax::mapping::test
