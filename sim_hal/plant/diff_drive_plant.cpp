#include "sim_hal/plant/diff_drive_plant.hpp"

#include <Eigen/LU>
#include <cmath>
#include <numbers>

#include "sim_hal/plant/rk4.hpp"

namespace parallax::sim {

namespace {

double wrap_angle_rad(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double w = a - kTwoPi * std::floor((a + std::numbers::pi) / kTwoPi);
  return w >= std::numbers::pi ? w - kTwoPi : w;  // floor rounding at the seam
}

// Wheel inertia matrix M in M·dω/dt = τ: force balance of the chassis (mass m, yaw inertia
// I, wheel radius r, track W) with rolling wheels gives the diagonal J + r²(m/4 + I/W²)
// and the coupling r²(m/4 − I/W²).
Eigen::Matrix2d wheel_inertia(const config::RobotParams& p, bool chassis) {
  const double j = p.motor.rotor_inertia_kg_m2;
  Eigen::Matrix2d m = Eigen::Matrix2d::Identity() * j;
  if (chassis) {
    const double r2 = p.chassis.wheel_radius_m * p.chassis.wheel_radius_m;
    const double w2 = p.chassis.track_width_m * p.chassis.track_width_m;
    const double lin = p.chassis.mass_kg / 4.0;
    const double yaw = p.chassis.yaw_inertia_kg_m2 / w2;
    m(0, 0) = m(1, 1) = j + r2 * (lin + yaw);
    m(0, 1) = m(1, 0) = r2 * (lin - yaw);
  }
  return m;
}

}  // namespace

DiffDrivePlant::DiffDrivePlant(const config::RobotParams& params, PlantOptions options)
    : params_(params),
      options_(options),
      mode_(options.mode),
      inertia_inv_(wheel_inertia(params, options.chassis_inertia).inverse()),
      slip_(options.slip),
      encoder_left_(params.chassis.encoder_ticks_per_rev, options.encoder_noise_ticks,
                    options.seed),
      // A different stream per wheel, so that one wheel's noise does not mirror the other's.
      encoder_right_(params.chassis.encoder_ticks_per_rev, options.encoder_noise_ticks,
                     options.seed ^ 0x5DEECE66DULL) {
  sample_encoders();
}

void DiffDrivePlant::set_motor_voltage_v(double left_v, double right_v) {
  voltage_v_ = {left_v, right_v};
}

void DiffDrivePlant::set_motor_voltage_v(Side side, double v) {
  voltage_v_[side] = v;
}

void DiffDrivePlant::set_wheel_omega_rad_s(double left_rad_s, double right_rad_s) {
  set_wheel_omega_rad_s(Side::kLeft, left_rad_s);
  set_wheel_omega_rad_s(Side::kRight, right_rad_s);
}

void DiffDrivePlant::set_wheel_omega_rad_s(Side side, double omega_rad_s) {
  if (blocked_) return;
  x_(side == Side::kLeft ? kOmegaL : kOmegaR) = omega_rad_s;
}

void DiffDrivePlant::set_load_torque_nm(double left_nm, double right_nm) {
  load_nm_ = {left_nm, right_nm};
}

void DiffDrivePlant::set_slip(double left, double right) {
  slip_ = {left, right};
}

void DiffDrivePlant::set_blocked(bool blocked) {
  blocked_ = blocked;
  if (blocked_) {
    x_(kOmegaL) = 0.0;
    x_(kOmegaR) = 0.0;
  }
}

void DiffDrivePlant::set_pose(const Pose2d& pose) {
  x_(kX) = pose.x_m;
  x_(kY) = pose.y_m;
  x_(kTheta) = pose.yaw_rad;
}

DiffDrivePlant::State DiffDrivePlant::derivative(const State& x) const {
  State dx = State::Zero();
  if (blocked_) return dx;
  const double r = params_.chassis.wheel_radius_m;
  const double v_left_m_s = (1.0 - slip_.left) * r * x(kOmegaL);
  const double v_right_m_s = (1.0 - slip_.right) * r * x(kOmegaR);
  const double v_m_s = 0.5 * (v_left_m_s + v_right_m_s);
  dx(kX) = v_m_s * std::cos(x(kTheta));
  dx(kY) = v_m_s * std::sin(x(kTheta));
  dx(kTheta) = (v_right_m_s - v_left_m_s) / params_.chassis.track_width_m;
  dx(kPhiL) = x(kOmegaL);
  dx(kPhiR) = x(kOmegaR);
  if (mode_ == InputMode::kVoltage) {
    const double b = params_.motor.viscous_friction_nm_s;
    const MotorOutput left = dc_motor(params_.motor, voltage_v_.left, x(kOmegaL));
    const MotorOutput right = dc_motor(params_.motor, voltage_v_.right, x(kOmegaR));
    const Eigen::Vector2d net_nm(left.torque_nm - b * x(kOmegaL) - load_nm_.left,
                                 right.torque_nm - b * x(kOmegaR) - load_nm_.right);
    dx.segment<2>(kOmegaL) = inertia_inv_ * net_nm;
  }
  return dx;
}

void DiffDrivePlant::step(double dt_s) {
  if (dt_s <= 0.0) return;
  x_ = rk4_step(x_, dt_s, [this](const State& s) { return derivative(s); });
  time_s_ += dt_s;
  sample_encoders();
}

void DiffDrivePlant::advance_s(double duration_s) {
  if (duration_s <= 0.0) return;
  // The 1e-9 keeps a duration that is an exact multiple of the substep (up to rounding)
  // from gaining one extra, tiny step.
  const auto n = static_cast<long>(std::ceil(duration_s / options_.substep_s - 1e-9));
  const long steps = n > 0 ? n : 1;
  const double h = duration_s / static_cast<double>(steps);
  for (long i = 0; i < steps; ++i)
    step(h);
}

void DiffDrivePlant::sample_encoders() {
  ticks_.left = encoder_left_.sample(x_(kPhiL));
  ticks_.right = encoder_right_.sample(x_(kPhiR));
}

Pose2d DiffDrivePlant::pose() const {
  return {x_(kX), x_(kY), wrap_angle_rad(x_(kTheta))};
}

WheelPair<double> DiffDrivePlant::wheel_omega_rad_s() const {
  return {x_(kOmegaL), x_(kOmegaR)};
}

WheelPair<double> DiffDrivePlant::wheel_angle_rad() const {
  return {x_(kPhiL), x_(kPhiR)};
}

WheelPair<MotorOutput> DiffDrivePlant::motor() const {
  if (mode_ != InputMode::kVoltage) return {};
  return {dc_motor(params_.motor, voltage_v_.left, x_(kOmegaL)),
          dc_motor(params_.motor, voltage_v_.right, x_(kOmegaR))};
}

double DiffDrivePlant::linear_m_s() const {
  if (blocked_) return 0.0;
  const double r = params_.chassis.wheel_radius_m;
  return 0.5 * r * ((1.0 - slip_.left) * x_(kOmegaL) + (1.0 - slip_.right) * x_(kOmegaR));
}

double DiffDrivePlant::angular_rad_s() const {
  if (blocked_) return 0.0;
  const double r = params_.chassis.wheel_radius_m;
  return r * ((1.0 - slip_.right) * x_(kOmegaR) - (1.0 - slip_.left) * x_(kOmegaL)) /
         params_.chassis.track_width_m;
}

double DiffDrivePlant::straight_line_inertia_kg_m2() const {
  const double j = params_.motor.rotor_inertia_kg_m2;
  if (!options_.chassis_inertia) return j;
  const double r = params_.chassis.wheel_radius_m;
  return j + r * r * params_.chassis.mass_kg / 2.0;
}

}  // namespace parallax::sim
