// The robot description: the robot's physical and timing parameters, the one place they
// are set (docs/design-defaults.md's defaults). kDefaultRobot is the robot that is built;
// every consumer receives a RobotParams and derives its own configuration from it, so the
// plant that is simulated is the plant that is controlled, and another robot is one
// changed description:
//   parallax-fw        fw::Mission::robot → fw_config.hpp (control::kinematic_limits,
//                      odometry_geometry, with_robot for the shield, memory, state and
//                      actions: firmware/control/robot_configs.hpp), task periods, DDS sink
//   parallax-sim       sim::SimConfig::robot → sim::SimRobot (plant, collision disc, camera
//                      rig), world validation, planner, map
//   DQN environment    dqn::EnvConfig::robot → kinematic plant, analytic and rendered
//                      observations, collision check, shield, memory
//   parallax-drive     kinematics and odometry of kDefaultRobot
// The component configs' own defaults are kDefaultRobot's values (never literal copies).
//
// Frames: world frame x east, y north, z up, origin at the arena's south-west corner;
// body frame x forward, y left, z up, origin between the wheels on the floor. Angles are
// counter-clockwise positive, in radians.
#pragma once

#include <cstdint>

namespace parallax::config {

struct Chassis {
  double wheel_radius_m = 0.05;
  double track_width_m = 0.30;       // distance between the wheel contact points
  double footprint_radius_m = 0.20;  // circle used for collision and planning
  double height_m = 0.30;            // obstacles' parts above this cannot touch the robot
  double mass_kg = 4.0;
  double yaw_inertia_kg_m2 = 0.08;
  std::int32_t encoder_ticks_per_rev = 4096;
};

struct Limits {
  double max_linear_m_s = 0.5;
  double max_angular_rad_s = 2.0;
  double max_linear_accel_m_s2 = 1.0;
  double max_angular_accel_rad_s2 = 6.0;
  double max_wheel_rad_s = 20.0;  // motor speed limit (at nominal voltage)
};

// DC motor + gearbox, referred to the wheel shaft.
struct Motor {
  double supply_voltage_v = 12.0;
  double torque_constant_nm_a = 0.35;  // = back-EMF constant in V·s/rad
  double resistance_ohm = 2.0;
  double max_current_a = 4.0;          // driver current limit → torque limit
  double rotor_inertia_kg_m2 = 0.004;  // reflected to the wheel
  double viscous_friction_nm_s = 0.01;
};

struct StereoCamera {
  std::uint16_t width_px = 320;
  std::uint16_t height_px = 240;
  double baseline_m = 0.12;
  double hfov_rad = 1.2217304763960306;  // 70°
  double mount_height_m = 0.25;
  double mount_pitch_rad = 0.0;   // positive pitches the camera down
  double mount_forward_m = 0.10;  // ahead of the wheel axle
  double rate_hz = 10.0;
  // Focal length in pixels from the horizontal field of view (square pixels: fy = fx).
  [[nodiscard]] double fx_px() const;
  // Principal point at the image centre, pixel centres at integer coordinates. The renderer
  // and the identity calibration both take it from here, so they cannot disagree.
  [[nodiscard]] double cx_px() const { return 0.5 * (width_px - 1); }
  [[nodiscard]] double cy_px() const { return 0.5 * (height_px - 1); }
};

struct Timing {
  double control_rate_hz = 100.0;
  double decision_rate_hz = 10.0;
  double motor_command_timeout_s = 0.2;  // motor controllers brake after this
};

struct RobotParams {
  Chassis chassis{};
  Limits limits{};
  Motor motor{};
  StereoCamera camera{};
  Timing timing{};
};

inline constexpr RobotParams kDefaultRobot{};

}  // namespace parallax::config
