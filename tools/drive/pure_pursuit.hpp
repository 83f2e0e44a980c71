// Pure-pursuit path following: the stand-in "brain" that drives the simulated robot along
// the planner's path before the firmware and its DQN exist (and a classical reference
// afterwards). Steers toward the point `lookahead_m` ahead on the path.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "firmware/control/diff_drive_kinematics.hpp"
#include "firmware/control/odometry.hpp"

namespace parallax::tools {

struct PursuitOptions {
  double lookahead_m = 0.35;
  double cruise_m_s = 0.35;
  double goal_tolerance_m = 0.10;
  double slow_radius_m = 0.5;  // slows down linearly inside this distance of the goal
};

class PurePursuit {
 public:
  PurePursuit(std::vector<Eigen::Vector2d> path_m, PursuitOptions o);

  // Velocity command for the current pose; zero once the goal is reached.
  control::BodyVelocity command(const control::Pose2& pose);
  [[nodiscard]] bool done() const { return done_; }

 private:
  std::vector<Eigen::Vector2d> path_m_;
  PursuitOptions opt_;
  std::size_t segment_ = 0;  // index of the path segment the robot is on
  bool done_ = false;
};

}  // namespace parallax::tools
