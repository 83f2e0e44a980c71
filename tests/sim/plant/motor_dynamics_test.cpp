// The DC-motor dynamics of the plant against the first-order closed forms, and the two
// clamps (supply voltage, driver current limit) shown engaging.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/plant/dc_motor.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"

namespace parallax::sim {
namespace {

const config::RobotParams& kRobot = config::kDefaultRobot;
const config::Motor& kMotor = config::kDefaultRobot.motor;

PlantOptions wheel_only() {
  PlantOptions o;
  o.chassis_inertia = false;
  return o;
}

// Steps `volts` on both wheels from rest and checks ω(τ) = 63.2 % and ω(∞) = K·u.
void expect_first_order(DiffDrivePlant& p, double volts, double tau_s) {
  p.set_motor_voltage_v(volts, volts);
  const double final_rad_s = motor_steady_omega_rad_s(kMotor, volts);
  p.advance_s(tau_s);
  ASSERT_FALSE(p.motor().left.current_limited) << "the step must stay in the linear range";
  EXPECT_NEAR(p.wheel_omega_rad_s().left / final_rad_s, 1.0 - std::exp(-1.0), 0.02);
  // Tighter than the brief's 2 %: RK4 at 1 kHz follows the exponential closely.
  EXPECT_NEAR(p.wheel_omega_rad_s().left / final_rad_s, 1.0 - std::exp(-1.0), 1e-6);
  p.advance_s(15.0 * tau_s);
  EXPECT_NEAR(p.wheel_omega_rad_s().left, final_rad_s, 1e-4 * final_rad_s);
  EXPECT_NEAR(p.wheel_omega_rad_s().right, final_rad_s, 1e-4 * final_rad_s);
}

TEST(PlantMotor, StepResponseMatchesTimeConstant) {
  const double tau_s = motor_time_constant_s(kMotor, kMotor.rotor_inertia_kg_m2);
  // τ = J·R/(kt·ke + b·R) with the default parameters: 0.004·2/(0.35² + 0.01·2).
  EXPECT_NEAR(tau_s, 0.008 / 0.1425, 1e-12);
  DiffDrivePlant p(kRobot, wheel_only());
  expect_first_order(p, 6.0, tau_s);  // 6 V: 3 A at stall, under the 4 A limit
}

TEST(PlantMotor, ChassisMassSlowsStraightLineResponse) {
  DiffDrivePlant p(kRobot);  // chassis inertia on (the default)
  const double j = p.straight_line_inertia_kg_m2();
  EXPECT_NEAR(j, kMotor.rotor_inertia_kg_m2 + 0.05 * 0.05 * kRobot.chassis.mass_kg / 2.0, 1e-15);
  expect_first_order(p, 6.0, motor_time_constant_s(kMotor, j));
}

TEST(PlantMotor, SpinResponseUsesYawInertia) {
  DiffDrivePlant p(kRobot);
  const auto& c = kRobot.chassis;
  const double j_spin = kMotor.rotor_inertia_kg_m2 + 2.0 * c.wheel_radius_m * c.wheel_radius_m *
                                                         c.yaw_inertia_kg_m2 /
                                                         (c.track_width_m * c.track_width_m);
  const double tau_s = motor_time_constant_s(kMotor, j_spin);
  p.set_motor_voltage_v(-6.0, 6.0);
  p.advance_s(tau_s);
  const double final_rad_s = motor_steady_omega_rad_s(kMotor, 6.0);
  EXPECT_NEAR(p.wheel_omega_rad_s().right / final_rad_s, 1.0 - std::exp(-1.0), 1e-6);
  EXPECT_NEAR(p.wheel_omega_rad_s().left, -p.wheel_omega_rad_s().right, 1e-12);
}

TEST(PlantMotor, SupplyVoltageClampEngages) {
  DiffDrivePlant p(kRobot, wheel_only());
  p.set_motor_voltage_v(100.0, -100.0);
  p.advance_s(2.0);
  const auto m = p.motor();
  EXPECT_TRUE(m.left.voltage_limited);
  EXPECT_EQ(m.left.voltage_v, kMotor.supply_voltage_v);
  EXPECT_EQ(m.right.voltage_v, -kMotor.supply_voltage_v);
  // Final speed is the steady state at the supply, not at the 100 V asked for.
  const double max_rad_s = motor_steady_omega_rad_s(kMotor, kMotor.supply_voltage_v);
  EXPECT_NEAR(p.wheel_omega_rad_s().left, max_rad_s, 1e-6);
  EXPECT_NEAR(p.wheel_omega_rad_s().right, -max_rad_s, 1e-6);
}

TEST(PlantMotor, CurrentLimitClampsTorque) {
  // 12 V at standstill asks 6 A; the driver gives 4 A, so until back-EMF brings the free
  // current under the limit (ω < (u − R·i_max)/ke) the wheel obeys J·dω/dt = kt·i_max − b·ω.
  DiffDrivePlant p(kRobot, wheel_only());
  p.set_motor_voltage_v(12.0, 12.0);
  p.step(1e-6);
  EXPECT_TRUE(p.motor().left.current_limited);
  EXPECT_DOUBLE_EQ(p.motor().left.current_a, kMotor.max_current_a);
  EXPECT_DOUBLE_EQ(p.motor().left.torque_nm, kMotor.torque_constant_nm_a * kMotor.max_current_a);
  const double j = kMotor.rotor_inertia_kg_m2;
  const double b = kMotor.viscous_friction_nm_s;
  const double torque = kMotor.torque_constant_nm_a * kMotor.max_current_a;
  auto limited_omega = [&](double t_s) { return torque / b * (1.0 - std::exp(-b * t_s / j)); };
  p.advance_s(0.02 - 1e-6);
  EXPECT_TRUE(p.motor().left.current_limited);
  EXPECT_NEAR(p.wheel_omega_rad_s().left, limited_omega(0.02), 1e-6);
  // Without the limit it would be far ahead: the clamp is what made the difference.
  const double unlimited = motor_steady_omega_rad_s(kMotor, 12.0) *
                           (1.0 - std::exp(-0.02 / motor_time_constant_s(kMotor, j)));
  EXPECT_GT(unlimited, 1.2 * limited_omega(0.02));
  // Later the limit releases and the speed settles at the unclamped steady state.
  p.advance_s(1.0);
  EXPECT_FALSE(p.motor().left.current_limited);
  EXPECT_NEAR(p.wheel_omega_rad_s().left, motor_steady_omega_rad_s(kMotor, 12.0), 1e-4);
}

TEST(PlantMotor, LoadTorqueLowersSteadyState) {
  DiffDrivePlant p(kRobot, wheel_only());
  p.set_motor_voltage_v(6.0, 6.0);
  p.set_load_torque_nm(0.2, 0.0);
  p.advance_s(2.0);
  const double k = kMotor.torque_constant_nm_a;
  const double r = kMotor.resistance_ohm;
  const double want = (k * 6.0 / r - 0.2) / (k * k / r + kMotor.viscous_friction_nm_s);
  EXPECT_NEAR(p.wheel_omega_rad_s().left, want, 1e-6);
  EXPECT_NEAR(p.wheel_omega_rad_s().right, motor_steady_omega_rad_s(kMotor, 6.0), 1e-6);
}

TEST(PlantMotor, WheelSpeedModeHasNoMotor) {
  PlantOptions o;
  o.mode = InputMode::kWheelSpeed;
  DiffDrivePlant p(kRobot, o);
  p.set_motor_voltage_v(12.0, 12.0);  // no effect in this mode
  p.set_wheel_omega_rad_s(3.0, 4.0);
  p.advance_s(1.0);
  EXPECT_EQ(p.wheel_omega_rad_s().left, 3.0);
  EXPECT_EQ(p.wheel_omega_rad_s().right, 4.0);
  EXPECT_EQ(p.motor().left.current_a, 0.0);
  // Switching to voltage mode carries on from the present speeds.
  p.set_input_mode(InputMode::kVoltage);
  p.set_motor_voltage_v(0.0, 0.0);
  p.step(1e-3);
  EXPECT_LT(p.wheel_omega_rad_s().left, 3.0);
  EXPECT_GT(p.wheel_omega_rad_s().left, 2.5);
}

}  // namespace
}  // namespace parallax::sim
