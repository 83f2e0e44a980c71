#include "tools/drive/pure_pursuit.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::tools {

PurePursuit::PurePursuit(std::vector<Eigen::Vector2d> path_m, PursuitOptions o)
    : path_m_(std::move(path_m)), opt_(o) {
  done_ = path_m_.size() < 2;
}

control::BodyVelocity PurePursuit::command(const control::Pose2& pose) {
  if (done_) return {};
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  const double to_goal = (path_m_.back() - p).norm();
  if (to_goal < opt_.goal_tolerance_m) {
    done_ = true;
    return {};
  }
  // Advance the segment index past segments whose end is closer than the lookahead.
  while (segment_ + 2 < path_m_.size() && (path_m_[segment_ + 1] - p).norm() < opt_.lookahead_m) {
    ++segment_;
  }
  // Lookahead point: walk forward along the path from the projection on the segment.
  const Eigen::Vector2d a = path_m_[segment_];
  const Eigen::Vector2d b = path_m_[segment_ + 1];
  const Eigen::Vector2d ab = b - a;
  const double len2 = std::max(ab.squaredNorm(), 1e-12);
  double s = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  Eigen::Vector2d target = a + s * ab;
  double remaining = opt_.lookahead_m;
  std::size_t k = segment_;
  while (remaining > 0.0) {
    const Eigen::Vector2d seg_end = path_m_[k + 1];
    const double d = (seg_end - target).norm();
    if (d >= remaining) {
      target += (seg_end - target) * (remaining / d);
      break;
    }
    remaining -= d;
    target = seg_end;
    if (k + 2 >= path_m_.size()) break;
    ++k;
  }
  const Eigen::Vector2d rel = target - p;
  const double heading_err = control::wrap_angle_rad(std::atan2(rel.y(), rel.x()) - pose.yaw_rad);
  const double dist = std::max(rel.norm(), 1e-6);
  double v = opt_.cruise_m_s * std::clamp(to_goal / opt_.slow_radius_m, 0.25, 1.0);
  // Turn on the spot when the target is far off the heading; otherwise the pursuit arc.
  if (std::fabs(heading_err) > 1.0) v = 0.0;
  const double curvature = 2.0 * std::sin(heading_err) / dist;
  double omega = v > 0.0 ? v * curvature : std::copysign(1.5, heading_err);
  return {v, omega};
}

}  // namespace parallax::tools
