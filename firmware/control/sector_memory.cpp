#include "firmware/control/sector_memory.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::control {

CameraColumns CameraColumns::from(const SectorMemoryConfig& c) {
  const double w = std::max(c.image_width_px, 1);
  CameraColumns k;
  k.tan_half_fov = std::tan(std::clamp(0.5 * c.hfov_rad, 1e-3, 1.5));
  k.fx_px = 0.5 * w / k.tan_half_fov;
  k.cx_px = 0.5 * (w - 1.0);
  return k;
}

void SectorMemory::clear() {
  size_ = 0;
  evicted_ = 0;
  cam_ = CameraColumns::from(cfg_);
  cfg_.points_per_sector = std::clamp<std::size_t>(cfg_.points_per_sector, 1, kMaxPointsPerSector);
}

double SectorMemory::column_bearing_rad(double u_px) const {
  return std::atan((cam_.cx_px - u_px) / cam_.fx_px);
}

double SectorMemory::sector_centre_rad(std::size_t k) const {
  const std::size_t i = std::min(k, kSectors - 1);
  return 0.5 * (cfg_.edges_rad[i] + cfg_.edges_rad[i + 1]);
}

void SectorMemory::push(double x_m, double y_m, double t_s) {
  if (size_ == kMemoryCapacity) {  // evict the oldest (index 0)
    for (std::size_t i = 1; i < kMemoryCapacity; ++i)
      pts_[i - 1] = pts_[i];
    --size_;
    ++evicted_;
  }
  pts_[size_++] = {x_m, y_m, t_s};
}

void SectorMemory::update(const SectorDistances& camera, const Pose2& pose, double t_s) {
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  const double ex = pose.x_m + cfg_.mount_forward_m * c;
  const double ey = pose.y_m + cfg_.mount_forward_m * s;
  const double max_r2 = cfg_.max_range_m * cfg_.max_range_m;
  const double keep2 = cfg_.keep_within_m * cfg_.keep_within_m;
  // 1. Forget old, far and in-FOV points (order kept: oldest first).
  std::size_t keep = 0;
  for (std::size_t i = 0; i < size_; ++i) {
    const MemoryPoint& p = pts_[i];
    const double rx = p.x_m - pose.x_m;
    const double ry = p.y_m - pose.y_m;
    const double r2 = rx * rx + ry * ry;
    if (!(r2 <= max_r2)) continue;  // also drops NaN points
    const bool near = r2 < keep2;
    if (!near && !(t_s - p.t_s <= cfg_.horizon_s)) continue;  // also drops NaN times
    const double dx = p.x_m - ex;
    const double dy = p.y_m - ey;
    const double z = c * dx + s * dy;     // forward, camera frame
    const double lat = -s * dx + c * dy;  // left
    const double reach = z * cam_.tan_half_fov;
    // In view of the left eye and, with a baseline, of the right eye (lat − (−T)).
    if (z > 0.0 && std::fabs(lat) <= reach && lat + cfg_.stereo_baseline_m <= reach) continue;
    pts_[keep++] = p;
  }
  size_ = keep;
  // 2. The current frame's readings as points.
  const double w = std::max(cfg_.image_width_px, 1);
  const double band = w / static_cast<double>(kSectors);
  const std::size_t n = cfg_.points_per_sector;
  for (std::size_t k = 0; k < kSectors; ++k) {
    const double z = camera.nearest_m[k];
    if (!std::isfinite(z) || z <= 0.0 || z >= cfg_.max_range_m - 1e-9) continue;
    const int layers = cfg_.body_depth_m > 0.0 ? 2 : 1;  // the face, then its body
    for (std::size_t j = 0; j < n; ++j) {
      const double u =
          band * (static_cast<double>(k) + (static_cast<double>(j) + 0.5) / static_cast<double>(n));
      const double slope = (cam_.cx_px - u) / cam_.fx_px;  // lateral per forward, camera frame
      for (int layer = 0; layer < layers; ++layer) {
        const double zz = z + layer * cfg_.body_depth_m;
        const double lat = zz * slope;
        push(ex + c * zz - s * lat, ey + s * zz + c * lat, t_s);
      }
    }
  }
}

SectorDistances SectorMemory::sectors(const Pose2& pose) const {
  SectorDistances out;
  out.nearest_m.fill(cfg_.max_range_m);
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  for (std::size_t i = 0; i < size_; ++i) {
    const double dx = pts_[i].x_m - pose.x_m;
    const double dy = pts_[i].y_m - pose.y_m;
    const double fwd = c * dx + s * dy;
    const double lat = -s * dx + c * dy;
    const double b = std::atan2(lat, fwd);
    if (b > cfg_.edges_rad[0] || b <= cfg_.edges_rad[kSectors]) continue;
    std::size_t k = 0;
    while (k + 1 < kSectors && b <= cfg_.edges_rad[k + 1])
      ++k;
    out.nearest_m[k] = std::min(out.nearest_m[k], std::hypot(dx, dy));
  }
  return out;
}

}  // namespace parallax::control
