// Where the camera has recently seen free floor: the last camera views (eye pose + the five
// sector depths), kept so the action shield can refuse to drive into space nobody looked at.
//
// Why: with a ±35° camera, most collisions left after the action shield were arcs into an obstacle
// beside the robot that the camera had never seen (docs/experiments/dqn-2026-12.md, "Failure
// analysis": obstacles hit at 45–90° bearing with every action marked safe). SectorMemory only
// stores what was seen; this stores where nothing was seen *because someone looked*.
//
// A point is seen free when some stored view had it in front of the eye (Z > 0), inside
// the field of view, and nearer (depth along the optical axis) than that sector's reading;
// a sector reading ≥ max_range_m counts as free up to max_range_m. Views older than
// horizon_s are dropped; the capacity (kMaxViews, oldest evicted) bounds every loop. No
// heap, no exceptions. Geometry (image width, HFOV, eye mount) is SectorMemoryConfig's.
#pragma once

#include <array>
#include <cstddef>

#include "firmware/control/odometry.hpp"
#include "firmware/control/sector_memory.hpp"
#include "firmware/control/state_builder.hpp"

namespace parallax::control {

inline constexpr std::size_t kMaxViews = 96;  // 6 s at 15 Hz, 9.6 s at the 10 Hz decision rate

class ViewMemory {
 public:
  explicit ViewMemory(const SectorMemoryConfig& c = {}) : cfg_(c) { clear(); }

  void clear();
  // One camera frame, as SectorMemory::update (same arguments, same frames).
  void update(const SectorDistances& camera, const Pose2& pose, double t_s);
  // True when a stored view saw the floor point (x_m, y_m) (odometry frame) free.
  [[nodiscard]] bool seen_free(double x_m, double y_m) const;
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  struct View {
    double ex_m = 0.0, ey_m = 0.0;  // eye position, odometry frame
    double cos_yaw = 1.0, sin_yaw = 0.0;
    double t_s = 0.0;
    std::array<double, kSectors> depth_m{};  // free up to this depth, per sector
  };
  SectorMemoryConfig cfg_;
  std::array<View, kMaxViews> views_{};  // ring, newest at head_ - 1
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  CameraColumns cam_;
};

}  // namespace parallax::control
