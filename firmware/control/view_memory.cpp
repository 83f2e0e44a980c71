#include "firmware/control/view_memory.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::control {

void ViewMemory::clear() {
  head_ = 0;
  size_ = 0;
  cam_ = CameraColumns::from(cfg_);
}

void ViewMemory::update(const SectorDistances& camera, const Pose2& pose, double t_s) {
  // Drop expired views from the tail (the ring is in time order).
  while (size_ > 0) {
    const View& oldest = views_[(head_ + kMaxViews - size_) % kMaxViews];
    if (t_s - oldest.t_s <= cfg_.horizon_s) break;
    --size_;
  }
  View& v = views_[head_];
  v.cos_yaw = std::cos(pose.yaw_rad);
  v.sin_yaw = std::sin(pose.yaw_rad);
  v.ex_m = pose.x_m + cfg_.mount_forward_m * v.cos_yaw;
  v.ey_m = pose.y_m + cfg_.mount_forward_m * v.sin_yaw;
  v.t_s = t_s;
  for (std::size_t k = 0; k < kSectors; ++k) {
    const double z = camera.nearest_m[k];
    // NaN or non-positive readings see nothing; "free" readings see up to the range.
    v.depth_m[k] = std::isfinite(z) && z > 0.0 ? std::min(z, cfg_.max_range_m) : 0.0;
  }
  head_ = (head_ + 1) % kMaxViews;
  size_ = std::min(size_ + 1, kMaxViews);
}

bool ViewMemory::seen_free(double x_m, double y_m) const {
  const double w = std::max(cfg_.image_width_px, 1);
  const double band = w / static_cast<double>(kSectors);
  for (std::size_t i = 0; i < size_; ++i) {
    const View& v = views_[(head_ + kMaxViews - 1 - i) % kMaxViews];
    const double dx = x_m - v.ex_m;
    const double dy = y_m - v.ey_m;
    const double z = v.cos_yaw * dx + v.sin_yaw * dy;
    if (!(z > 0.0)) continue;
    const double lat = -v.sin_yaw * dx + v.cos_yaw * dy;
    // The left eye's whole field, even with SectorMemoryConfig::stereo_baseline_m set: also leaving
    // out the half-occluded strip at the left border was measured in HIL on unseen worlds and
    // did worse (the record: docs/experiments/dqn-2026-12.md).
    if (std::fabs(lat) > z * cam_.tan_half_fov) continue;
    const double u = cam_.cx_px - cam_.fx_px * lat / z;
    const auto k = static_cast<std::size_t>(std::clamp(u / band, 0.0, kSectors - 1.0));
    if (z < v.depth_m[k]) return true;
  }
  return false;
}

}  // namespace parallax::control
