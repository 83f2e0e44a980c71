// Ego-centric short-term obstacle memory for the policy state.
//
// Problem it solves: the camera sees ±35°; an obstacle the robot has just turned away from
// leaves every camera sector, the memoryless state reads "free", and the policy (driven by
// the heading reward) turns back into it. SectorMemory keeps the obstacle points of the
// last `horizon_s` seconds in the odometry frame and re-projects them into kSectors
// *virtual* sectors spanning a wider field (default ±100°) around the robot, so the state
// keeps its 7 values (5 sectors + goal distance + heading error) and the network its
// paper shape 7 → 32 → 32 → 5.
//
// Per camera frame (update()):
//   1. stored points that are older than horizon_s (unless nearer than keep_within_m),
//      farther than max_range_m from the robot, or inside the current camera field of
//      view (with stereo_baseline_m: inside both eyes' fields) are removed (the current frame
//      is the truth inside the FOV — no stale points in front of the camera);
//   2. each camera sector with a reading < max_range_m adds points_per_sector points at
//      its depth Z (depth along the optical axis from the eye), spread evenly across the
//      sector's columns: camera point (Z, Z·tan θ), eye mount_forward_m ahead of the axle,
//      then into the odometry frame with the pose of the frame.
// Virtual sectors (sectors()): per point, bearing from the robot centre relative to the
// heading and range from the robot centre; sector i holds bearings in
// (edges_rad[i+1], edges_rad[i]] (edges descending: sector 0 left, sector 4 right, like the
// camera sectors); each sector keeps the nearest range; empty sectors read max_range_m.
// Distances are ranges from the robot centre, so with min_range_m = footprint radius the
// normalised state reads its minimum exactly at contact.
//
// Fixed capacity (kMemoryCapacity points, oldest evicted first and counted), no heap, no
// exceptions, every loop bounded by the capacity. The same class feeds the training
// environment (tools/dqn) and the firmware's perception/decision task.
#pragma once

#include <array>
#include <cstddef>
#include <numbers>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/odometry.hpp"
#include "firmware/control/state_builder.hpp"

namespace parallax::control {

inline constexpr std::size_t kMemoryCapacity = 512;
inline constexpr std::size_t kMaxPointsPerSector = 8;

struct SectorMemoryConfig {
  // The camera's geometry (the default robot's; with_robot(SectorMemoryConfig, robot) sets
  // another robot's, robot_configs.hpp).
  int image_width_px = config::kDefaultRobot.camera.width_px;
  double hfov_rad = config::kDefaultRobot.camera.hfov_rad;
  double mount_forward_m = config::kDefaultRobot.camera.mount_forward_m;  // eye ahead of the axle
  double max_range_m = 5.0;  // readings ≥ this are "free"; points beyond are dropped
  // Lifetime of a point. 6 s (was 3 s): with 3 s an obstacle passed slowly on the side had expired
  // before the robot was past it (docs/experiments/dqn-2026-12.md, failure analysis); the shipped
  // policy (models/policy_dqn.pxpl) was trained with 6 s.
  double horizon_s = 6.0;
  // Points nearer than this to the robot centre outlive horizon_s (0 = off). Why: the time horizon
  // fails when the robot creeps past an obstacle at the floor speed: after 6 s beside it the point
  // expired while still 0.25 m away, every action read safe, and the robot turned into it
  // (docs/experiments/dqn-2026-12.md, failure analysis). Odometry drift over the distance driven
  // near a point is small, and a kept point still leaves the memory once the camera looks at it
  // again (the frame is the truth inside the FOV) or it is farther.
  double keep_within_m = 0.0;
  // Stereo baseline (m; 0 = off). On, a frame clears only the points that both eyes see: the left
  // camera's frustum less the strip on its left that the right eye, `baseline` to the right, does
  // not see. Why: the left image is the reference, and a point there has no match (stereo's
  // half-occlusion, the left-border strip u < fx·T/Z), so the frame's reading for it is free or too
  // far; it must not erase what an earlier frame, seeing the point in the middle of the view,
  // measured (docs/experiments/dqn-2026-12.md, the gap).
  double stereo_baseline_m = 0.0;
  // Body depth (m; 0 = off): each reading also adds its points this far behind the face,
  // along the same rays. Why: the camera sees only an obstacle's near face, and once the
  // robot is beside the obstacle the face's points lie behind it while the nearest surface,
  // never seen, is the side. Memory points were 0.26–0.34 m off when the true surface was
  // 0.22 m off, and the shield let the robot brush it (docs/experiments/dqn-2026-12.md,
  // "Obstacle bodies"). For the shield's memory; the policy's state memory stays as trained.
  double body_depth_m = 0.0;
  std::size_t points_per_sector = 3;  // 1..kMaxPointsPerSector
  // Virtual sector edges, bearing from the robot centre, CCW positive, descending.
  std::array<double, kSectors + 1> edges_rad{
      100.0 * std::numbers::pi / 180.0, 25.0 * std::numbers::pi / 180.0,
      8.0 * std::numbers::pi / 180.0,   -8.0 * std::numbers::pi / 180.0,
      -25.0 * std::numbers::pi / 180.0, -100.0 * std::numbers::pi / 180.0};
};

// The camera's pinhole columns, derived once from SectorMemoryConfig: the one derivation
// for every memory that projects points into the image (SectorMemory, ViewMemory).
struct CameraColumns {
  double fx_px = 1.0;
  double cx_px = 0.0;
  double tan_half_fov = 0.0;
  static CameraColumns from(const SectorMemoryConfig& c);
};

struct MemoryPoint {
  double x_m = 0.0;  // odometry frame
  double y_m = 0.0;
  double t_s = 0.0;  // time it was observed
};

class SectorMemory {
 public:
  explicit SectorMemory(const SectorMemoryConfig& c = {}) : cfg_(c) { clear(); }

  void clear();
  // One camera frame: `camera` = the camera sectors (SectorAccumulator's output, depth
  // from the eye), seen from `pose` (odometry frame) at time t_s (non-decreasing).
  void update(const SectorDistances& camera, const Pose2& pose, double t_s);
  // The virtual sectors around `pose` from the stored points.
  [[nodiscard]] SectorDistances sectors(const Pose2& pose) const;

  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t evicted() const { return evicted_; }  // overflow, total
  [[nodiscard]] const SectorMemoryConfig& config() const { return cfg_; }
  [[nodiscard]] const MemoryPoint& point(std::size_t i) const { return pts_[i]; }
  // Bearing (rad, CCW) of camera column u_px as seen from the eye.
  [[nodiscard]] double column_bearing_rad(double u_px) const;
  // Centre bearing of virtual sector k (for consumers such as the potential field).
  [[nodiscard]] double sector_centre_rad(std::size_t k) const;

 private:
  void push(double x_m, double y_m, double t_s);
  SectorMemoryConfig cfg_;
  std::array<MemoryPoint, kMemoryCapacity> pts_{};  // oldest first
  std::size_t size_ = 0;
  std::size_t evicted_ = 0;
  CameraColumns cam_;
};

}  // namespace parallax::control
