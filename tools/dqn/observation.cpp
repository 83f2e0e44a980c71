#include "tools/dqn/observation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace parallax::dqn {
namespace {

constexpr double kNearZ_m = 1e-3;
constexpr double kInf = std::numeric_limits<double>::infinity();

// First hit (depth = parameter, the direction has unit forward component) of the ray
// e + t·(f + s·l) with the footprint, in the camera frame: point (Z, Y) = t·(1, s).
double ray_hit_depth(const sim::Footprint& f, const Eigen::Vector2d& c_cam, double s,
                     const Eigen::Matrix2d& to_cam) {
  const Eigen::Vector2d d(1.0, s);
  if (f.shape == sim::Part::Shape::kCylinder) {
    const double a = d.squaredNorm();
    const double b = d.dot(c_cam);
    const double disc = b * b - a * (c_cam.squaredNorm() - f.radius_m * f.radius_m);
    if (disc < 0.0) return kInf;
    const double t = (b - std::sqrt(disc)) / a;
    return t > 0.0 ? t : kInf;
  }
  // Box: slab test in the box frame. Box axes in the camera frame.
  const Eigen::Rotation2Dd rot(f.yaw_rad);
  const Eigen::Matrix2d axes = to_cam * rot.toRotationMatrix();  // columns: box axes (cam)
  const Eigen::Vector2d o = axes.transpose() * (-c_cam);         // eye in the box frame
  const Eigen::Vector2d dir = axes.transpose() * d;
  double t0 = 0.0;
  double t1 = kInf;
  for (int k = 0; k < 2; ++k) {
    const double h = f.half_extent_m(k);
    if (std::fabs(dir(k)) < 1e-12) {
      if (std::fabs(o(k)) > h) return kInf;
      continue;
    }
    double ta = (-h - o(k)) / dir(k);
    double tb = (h - o(k)) / dir(k);
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0 > 0.0 ? t0 : kInf;
}

}  // namespace

AnalyticObservation::AnalyticObservation(const config::RobotParams& robot,
                                         const control::StateConfig& state,
                                         const AnalyticObsConfig& obs, bool dynamic)
    : robot_(robot), state_(state), obs_(obs), dynamic_(dynamic) {
  fx_ = robot.camera.fx_px();
  cx_ = 0.5 * (state.image_width_px - 1);
  half_fov_ = 0.5 * robot.camera.hfov_rad;
  tan_half_ = std::tan(half_fov_);
}

void AnalyticObservation::rebuild(const sim::World& w, double t_s) {
  footprints_ = sim::robot_level_footprints(w, t_s, {}, sim::Movers::kInclude);
  std::stable_sort(footprints_.begin(), footprints_.end(),
                   [](const sim::Footprint& a, const sim::Footprint& b) {
                     return a.obstacle_id < b.obstacle_id;
                   });
}

void AnalyticObservation::reset(const sim::World& w, std::uint64_t seed) {
  rng_.seed(seed);
  normal_.reset();
  rebuild(w, 0.0);
}

AnalyticObservation::Detection AnalyticObservation::see(const sim::Footprint& f, double ex_m,
                                                        double ey_m, double yaw_rad) const {
  Detection det;
  const double cy = std::cos(yaw_rad);
  const double sy = std::sin(yaw_rad);
  Eigen::Matrix2d to_cam;  // world → camera (Z forward, Y left)
  to_cam << cy, sy, -sy, cy;
  const Eigen::Vector2d c_cam =
      to_cam * Eigen::Vector2d(f.centre_m.x() - ex_m, f.centre_m.y() - ey_m);
  double th_lo = 0.0;  // bearing interval, CCW (left) positive
  double th_hi = 0.0;
  double front_depth = kInf;  // nearest depth if the nearest point is inside the FOV
  if (f.shape == sim::Part::Shape::kCylinder) {
    const double dist = c_cam.norm();
    if (c_cam.x() + f.radius_m <= kNearZ_m) return det;
    if (dist <= f.radius_m) {
      det = {true, 0.0, 2.0 * cx_, state_.min_range_m};
      return det;
    }
    if (dist - f.radius_m > state_.max_range_m) return det;
    const double th = std::atan2(c_cam.y(), c_cam.x());
    const double a = std::asin(f.radius_m / dist);
    th_lo = th - a;
    th_hi = th + a;
    if (std::fabs(th) <= half_fov_) front_depth = c_cam.x() - f.radius_m;
  } else {
    const Eigen::Rotation2Dd rot(f.yaw_rad);
    const Eigen::Matrix2d axes = to_cam * rot.toRotationMatrix();
    th_lo = kInf;
    th_hi = -kInf;
    double zmin = kInf;
    bool any_front = false;
    bool corner_min_in_fov = false;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d corner(k & 1 ? f.half_extent_m.x() : -f.half_extent_m.x(),
                                   k & 2 ? f.half_extent_m.y() : -f.half_extent_m.y());
      const Eigen::Vector2d p = c_cam + axes * corner;
      if (p.x() > kNearZ_m) any_front = true;
      const double th = std::atan2(p.y(), p.x());
      th_lo = std::min(th_lo, th);
      th_hi = std::max(th_hi, th);
      if (p.x() < zmin) {
        zmin = p.x();
        corner_min_in_fov = std::fabs(th) <= half_fov_;
      }
    }
    if (!any_front) return det;
    if (th_hi - th_lo > M_PI) {  // wraps behind the eye: touching; treat as full view
      det = {true, 0.0, 2.0 * cx_, std::max(zmin, state_.min_range_m)};
      return det;
    }
    if (zmin > state_.max_range_m) return det;
    if (corner_min_in_fov && zmin > 0.0) front_depth = zmin;
  }
  if (th_lo > half_fov_ || th_hi < -half_fov_) return det;
  const double lo = std::max(th_lo, -half_fov_);
  const double hi = std::min(th_hi, half_fov_);
  double depth = front_depth;
  if (!std::isfinite(depth)) {
    // Nearest point outside the FOV: the visible part's nearest depth is on an edge ray.
    if (th_hi >= half_fov_) depth = std::min(depth, ray_hit_depth(f, c_cam, tan_half_, to_cam));
    if (th_lo <= -half_fov_) depth = std::min(depth, ray_hit_depth(f, c_cam, -tan_half_, to_cam));
    if (!std::isfinite(depth)) depth = std::max(c_cam.x() - f.radius_m, kNearZ_m);
  }
  det.visible = true;
  det.u_left_px = cx_ - fx_ * std::tan(hi);
  det.u_right_px = cx_ - fx_ * std::tan(lo);
  det.depth_m = std::max(depth, kNearZ_m);
  return det;
}

double AnalyticObservation::matchable_from_px(double depth_m) const {
  return fx_ * robot_.camera.baseline_m / std::max(depth_m, kNearZ_m);
}

control::SectorDistances AnalyticObservation::observe(const sim::World& w, const sim::Pose2d& robot,
                                                      double t_s) {
  if (dynamic_) rebuild(w, t_s);
  const double cy = std::cos(robot.yaw_rad);
  const double sy = std::sin(robot.yaw_rad);
  const double ex = robot.x_m + robot_.camera.mount_forward_m * cy;
  const double ey = robot.y_m + robot_.camera.mount_forward_m * sy;
  const double noise_k = obs_.disparity_noise_px / (fx_ * robot_.camera.baseline_m);
  control::SectorAccumulator acc(state_);
  auto noisy = [&](double z) {
    if (noise_k <= 0.0) return z;
    return z + z * z * noise_k * normal_(rng_);
  };
  // Obstacles: one detection per obstacle (union of its footprints' spans, nearest depth).
  std::size_t i = 0;
  while (i < footprints_.size()) {
    const int id = footprints_[i].obstacle_id;
    Detection all;
    for (; i < footprints_.size() && footprints_[i].obstacle_id == id; ++i) {
      const Detection d = see(footprints_[i], ex, ey, robot.yaw_rad);
      if (!d.visible) continue;
      if (!all.visible) {
        all = d;
      } else {
        all.u_left_px = std::min(all.u_left_px, d.u_left_px);
        all.u_right_px = std::max(all.u_right_px, d.u_right_px);
        all.depth_m = std::min(all.depth_m, d.depth_m);
      }
    }
    if (!all.visible) continue;
    if (obs_.half_occlusion) {
      all.u_left_px = std::max(all.u_left_px, matchable_from_px(all.depth_m));
      if (all.u_left_px > all.u_right_px) continue;
    }
    if (obs_.dropout > 0.0 && uniform_(rng_) < obs_.dropout) continue;
    acc.add(all.u_left_px, all.u_right_px, std::max(noisy(all.depth_m), kNearZ_m));
  }
  if (obs_.include_walls) {
    // Depth along the ray through column u to the arena border (eye inside the arena).
    std::array<double, control::kSectors + 1> edge{};
    const double width = state_.image_width_px;
    for (std::size_t k = 0; k <= control::kSectors; ++k) {
      const double u = std::min(width * static_cast<double>(k) / control::kSectors, width - 1.0);
      const double s = -(u - cx_) / fx_;  // left component per unit forward
      const double dx = cy - s * sy;      // world direction of (1, s)
      const double dy = sy + s * cy;
      double t = kInf;
      if (dx > 1e-12) t = std::min(t, (w.size_x_m - ex) / dx);
      if (dx < -1e-12) t = std::min(t, -ex / dx);
      if (dy > 1e-12) t = std::min(t, (w.size_y_m - ey) / dy);
      if (dy < -1e-12) t = std::min(t, -ey / dy);
      edge[k] = std::max(t, kNearZ_m);
    }
    for (std::size_t k = 0; k < control::kSectors; ++k) {
      const double z = std::min(edge[k], edge[k + 1]);
      if (z > state_.max_range_m + 1.0) continue;
      // Hidden when even the sector's right edge column lies in the strip at its own depth.
      if (obs_.half_occlusion &&
          width * static_cast<double>(k + 1) / control::kSectors < matchable_from_px(edge[k + 1])) {
        continue;
      }
      if (obs_.wall_dropout > 0.0 && uniform_(rng_) < obs_.wall_dropout) continue;
      const double u_mid = width * (static_cast<double>(k) + 0.5) / control::kSectors;
      acc.add_column(u_mid, std::max(noisy(z), kNearZ_m));
    }
  }
  return acc.distances();
}

}  // namespace parallax::dqn
