// Fast plant for training: the body follows the commanded (v, ω) through the firmware's
// own limits (clamp_velocity, ramp_velocity at the 100 Hz control rate) and moves on exact
// arcs (integrate_arc) between control ticks. No motor dynamics: the RK4 plant
// (sim_hal/plant) at its 1 kHz step is ~100× too slow for 100k decisions/s; this plant is
// what the speed-tracking loop converges to, with the same acceleration limits.
#pragma once

#include <array>

#include "firmware/control/diff_drive_kinematics.hpp"
#include "firmware/control/odometry.hpp"

namespace parallax::dqn {

struct KinematicStep {
  std::array<control::Pose2, 17> waypoints{};  // pose after every substep (≤ 16) + start
  int count = 0;                               // substeps + 1 entries used
  double distance_m = 0.0;
};

class KinematicPlant {
 public:
  explicit KinematicPlant(const control::KinematicLimits& lim) : lim_(lim) {}
  void reset(const control::Pose2& pose);
  // Holds `target` for substeps × dt_s (substeps ≤ 16), ramping towards it each substep.
  KinematicStep step(const control::BodyVelocity& target, int substeps, double dt_s);
  void set_pose(const control::Pose2& p) { pose_ = p; }
  void stop() { vel_ = {}; }
  [[nodiscard]] const control::Pose2& pose() const { return pose_; }
  [[nodiscard]] const control::BodyVelocity& velocity() const { return vel_; }

 private:
  control::KinematicLimits lim_;
  control::Pose2 pose_{};
  control::BodyVelocity vel_{};
};

}  // namespace parallax::dqn
