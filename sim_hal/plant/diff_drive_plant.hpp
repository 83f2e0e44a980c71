// The robot's rigid-body plant: a differential drive with two DC motors, integrated with
// fixed-step RK4 on a 7-element state vector
//
//   [x_m, y_m, θ_rad, ω_left, ω_right, φ_left, φ_right]
//
// (pose in the world frame: x east, y north, θ counter-clockwise from x, body x forward;
// wheel speeds and unwrapped wheel angles in rad/s and rad, positive driving forward).
//
// Voltage mode: per wheel, current i = clamp((u − ke·ω)/R, ±i_max) with u clamped to
// ±supply, and M·dω/dt = kt·i − b·ω − load (M the wheels' inertia matrix, see
// PlantOptions::chassis_inertia). Wheel-speed mode: ω is imposed and only the kinematics
// are integrated. Collisions are the world's business: it calls set_blocked() at contact.
//
// step() and advance_s() do not allocate; the encoder counters are sampled after every
// step (with the seeded noise, if any).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/plant/dc_motor.hpp"
#include "sim_hal/plant/encoder.hpp"
#include "sim_hal/plant/plant_options.hpp"
#include "sim_hal/plant/wheel_pair.hpp"
#include "sim_hal/world/world.hpp"  // Pose2d

namespace parallax::sim {

class DiffDrivePlant {
 public:
  using State = Eigen::Matrix<double, 7, 1>;
  enum StateIndex : Eigen::Index { kX = 0, kY, kTheta, kOmegaL, kOmegaR, kPhiL, kPhiR };

  explicit DiffDrivePlant(const config::RobotParams& params, PlantOptions options = {});

  // --- inputs (held until changed) ---
  void set_motor_voltage_v(double left_v, double right_v);
  void set_motor_voltage_v(Side side, double v);
  // Sets the present wheel speeds. In wheel-speed mode they stay until set again; in
  // voltage mode they are an initial condition the motor dynamics carry on from. Ignored
  // while blocked.
  void set_wheel_omega_rad_s(double left_rad_s, double right_rad_s);
  void set_wheel_omega_rad_s(Side side, double omega_rad_s);
  void set_input_mode(InputMode mode) { mode_ = mode; }
  void set_load_torque_nm(double left_nm, double right_nm);  // opposes motion when positive
  void set_slip(double left, double right);
  // Blocked: the robot touches an obstacle and stops dead: pose frozen, wheels held at
  // zero speed (the motors then draw stall current). Unblocking resumes from rest.
  void set_blocked(bool blocked);
  void set_pose(const Pose2d& pose);

  // --- integration ---
  void step(double dt_s);             // one RK4 step of dt_s
  void advance_s(double duration_s);  // equal RK4 steps of at most options().substep_s

  // --- outputs ---
  [[nodiscard]] Pose2d pose() const;  // yaw wrapped to [−π, π)
  [[nodiscard]] WheelPair<double> wheel_omega_rad_s() const;
  [[nodiscard]] WheelPair<double> wheel_angle_rad() const;
  [[nodiscard]] WheelPair<std::int32_t> encoder_ticks() const { return ticks_; }
  // Motor voltage, current and torque at the present state and input (zeros in
  // wheel-speed mode, where no motor is modelled).
  [[nodiscard]] WheelPair<MotorOutput> motor() const;
  [[nodiscard]] double linear_m_s() const;     // body forward speed of the axle centre
  [[nodiscard]] double angular_rad_s() const;  // yaw rate
  [[nodiscard]] const State& state() const { return x_; }
  [[nodiscard]] double time_s() const { return time_s_; }
  [[nodiscard]] bool blocked() const { return blocked_; }
  [[nodiscard]] InputMode input_mode() const { return mode_; }
  [[nodiscard]] const PlantOptions& options() const { return options_; }
  [[nodiscard]] const config::RobotParams& params() const { return params_; }
  // The inertia each wheel sees when both turn together (straight-line driving): what a
  // speed controller is designed for. Equals the motor's J without chassis_inertia.
  [[nodiscard]] double straight_line_inertia_kg_m2() const;

 private:
  [[nodiscard]] State derivative(const State& x) const;
  void sample_encoders();

  config::RobotParams params_;
  PlantOptions options_;
  InputMode mode_;
  Eigen::Matrix2d inertia_inv_;  // M⁻¹ of the wheel dynamics
  State x_ = State::Zero();
  WheelPair<double> voltage_v_{};
  WheelPair<double> load_nm_{};
  WheelPair<double> slip_{};
  bool blocked_ = false;
  double time_s_ = 0.0;
  Encoder encoder_left_;
  Encoder encoder_right_;
  WheelPair<std::int32_t> ticks_{};
};

}  // namespace parallax::sim
