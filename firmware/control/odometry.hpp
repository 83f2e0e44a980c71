// Wheel odometry from encoder ticks with exact arc integration: between two feedback
// samples each wheel is assumed to turn at constant speed, so the body moves on a circular
// arc (or a straight line), which is integrated in closed form — no small-step error.
//
// Frame: the pose is in the odometry frame (the world frame when started at the true
// start pose): x, y in metres, yaw in radians CCW, wrapped to (-pi, pi].
#pragma once

#include <cstdint>

#include "firmware/config/robot_params.hpp"

namespace parallax::control {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// The default robot's wheels and encoders; another robot's: odometry_geometry(robot)
// (robot_configs.hpp).
struct OdometryGeometry {
  double wheel_radius_m = config::kDefaultRobot.chassis.wheel_radius_m;
  double track_width_m = config::kDefaultRobot.chassis.track_width_m;
  std::int32_t ticks_per_rev = config::kDefaultRobot.chassis.encoder_ticks_per_rev;
};

// Moves `pose` along the arc driven by wheel travels ds_left_m / ds_right_m.
Pose2 integrate_arc(const Pose2& pose, double ds_left_m, double ds_right_m, double track_width_m);

double wrap_angle_rad(double a);

class Odometry {
 public:
  explicit Odometry(OdometryGeometry g) : geom_(g) {}

  // Starts (or restarts) at `pose` with the current tick counts as reference.
  void reset(const Pose2& pose, std::int32_t left_ticks, std::int32_t right_ticks);
  // Integrates the travel since the previous update. Tick counters may wrap (int32).
  void update(std::int32_t left_ticks, std::int32_t right_ticks);

  [[nodiscard]] const Pose2& pose() const { return pose_; }
  [[nodiscard]] bool initialised() const { return initialised_; }
  [[nodiscard]] double distance_m() const { return distance_m_; }

 private:
  OdometryGeometry geom_;
  Pose2 pose_{};
  std::int32_t last_left_ = 0;
  std::int32_t last_right_ = 0;
  bool initialised_ = false;
  double distance_m_ = 0.0;
};

}  // namespace parallax::control
