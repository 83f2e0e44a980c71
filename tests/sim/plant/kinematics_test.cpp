// The plant's kinematics against closed forms, with imposed wheel speeds: straight line,
// constant-curvature arc and spin in place, over 10 s at the 1 kHz step.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "firmware/config/robot_params.hpp"
#include "firmware/core/heap_monitor.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"

namespace parallax::sim {
namespace {

constexpr double kTolM = 1e-6;
constexpr double kTolRad = 1e-6;

double angle_diff(double a, double b) {
  return std::remainder(a - b, 2.0 * std::numbers::pi);
}

DiffDrivePlant kinematic_plant(const Pose2d& start) {
  PlantOptions o;
  o.mode = InputMode::kWheelSpeed;
  DiffDrivePlant p(config::kDefaultRobot, o);
  p.set_pose(start);
  return p;
}

// Closed-form pose after t_s at constant wheel speeds (unicycle with v, w).
Pose2d closed_form(const Pose2d& p0, double omega_l, double omega_r, double t_s) {
  const auto& c = config::kDefaultRobot.chassis;
  const double v = 0.5 * c.wheel_radius_m * (omega_l + omega_r);
  const double w = c.wheel_radius_m * (omega_r - omega_l) / c.track_width_m;
  const double th = p0.yaw_rad + w * t_s;
  if (std::abs(w) < 1e-12) {
    return {p0.x_m + v * t_s * std::cos(p0.yaw_rad), p0.y_m + v * t_s * std::sin(p0.yaw_rad), th};
  }
  const double rho = v / w;
  return {p0.x_m + rho * (std::sin(th) - std::sin(p0.yaw_rad)),
          p0.y_m - rho * (std::cos(th) - std::cos(p0.yaw_rad)), th};
}

void expect_tracks_closed_form(double omega_l, double omega_r) {
  const Pose2d start{1.0, 2.0, 0.3};
  DiffDrivePlant p = kinematic_plant(start);
  p.set_wheel_omega_rad_s(omega_l, omega_r);
  double worst_m = 0.0;
  double worst_rad = 0.0;
  for (int second = 1; second <= 10; ++second) {
    p.advance_s(1.0);
    const Pose2d want = closed_form(start, omega_l, omega_r, second);
    const Pose2d got = p.pose();
    worst_m = std::max(worst_m, std::hypot(got.x_m - want.x_m, got.y_m - want.y_m));
    worst_rad = std::max(worst_rad, std::abs(angle_diff(got.yaw_rad, want.yaw_rad)));
  }
  EXPECT_LT(worst_m, kTolM);
  EXPECT_LT(worst_rad, kTolRad);
  EXPECT_NEAR(p.time_s(), 10.0, 1e-9);
}

TEST(PlantKinematics, StraightLine) {
  expect_tracks_closed_form(8.0, 8.0);
  // And the distance is what the wheels rolled: 10 s · r·ω.
  DiffDrivePlant p = kinematic_plant({0, 0, 0});
  p.set_wheel_omega_rad_s(8.0, 8.0);
  p.advance_s(10.0);
  EXPECT_NEAR(p.pose().x_m, 10.0 * 0.05 * 8.0, kTolM);
  EXPECT_NEAR(p.pose().y_m, 0.0, kTolM);
  EXPECT_NEAR(p.linear_m_s(), 0.4, 1e-12);
  EXPECT_NEAR(p.angular_rad_s(), 0.0, 1e-12);
}

TEST(PlantKinematics, ConstantCurvatureArc) {
  expect_tracks_closed_form(6.0, 10.0);  // left turn, radius 0.6 m
  expect_tracks_closed_form(9.0, -3.0);  // right turn tighter than the track
}

TEST(PlantKinematics, SpinInPlace) {
  expect_tracks_closed_form(-5.0, 5.0);
  DiffDrivePlant p = kinematic_plant({3.0, 3.0, 0.0});
  p.set_wheel_omega_rad_s(-5.0, 5.0);
  p.advance_s(10.0);
  EXPECT_NEAR(p.pose().x_m, 3.0, kTolM);
  EXPECT_NEAR(p.pose().y_m, 3.0, kTolM);
  // 10 s at 2·r·ω/W = 5/3 rad/s, reported wrapped to [−π, π).
  EXPECT_NEAR(angle_diff(p.pose().yaw_rad, 50.0 / 3.0), 0.0, kTolRad);
  EXPECT_GE(p.pose().yaw_rad, -std::numbers::pi);
  EXPECT_LT(p.pose().yaw_rad, std::numbers::pi);
}

TEST(PlantKinematics, SlipShortensTheGroundDistanceNotTheWheelAngle) {
  PlantOptions o;
  o.mode = InputMode::kWheelSpeed;
  o.slip = {0.1, 0.1};
  DiffDrivePlant p(config::kDefaultRobot, o);
  p.set_wheel_omega_rad_s(8.0, 8.0);
  p.advance_s(2.0);
  EXPECT_NEAR(p.pose().x_m, 0.9 * 2.0 * 0.05 * 8.0, kTolM);
  EXPECT_NEAR(p.wheel_angle_rad().left, 16.0, 1e-9);
  // Unequal slip turns the robot towards the slipping side.
  p.set_slip(0.2, 0.0);
  const double yaw0 = p.pose().yaw_rad;
  p.advance_s(1.0);
  EXPECT_GT(p.pose().yaw_rad, yaw0);
}

TEST(PlantKinematics, BlockedFreezesPoseAndWheels) {
  DiffDrivePlant p = kinematic_plant({1.0, 1.0, 0.5});
  p.set_wheel_omega_rad_s(8.0, 6.0);
  p.advance_s(0.5);
  const Pose2d at_contact = p.pose();
  const auto ticks_at_contact = p.encoder_ticks();
  p.set_blocked(true);
  p.set_wheel_omega_rad_s(8.0, 6.0);  // ignored while blocked
  p.advance_s(1.0);
  EXPECT_EQ(p.pose().x_m, at_contact.x_m);
  EXPECT_EQ(p.pose().y_m, at_contact.y_m);
  EXPECT_EQ(p.pose().yaw_rad, at_contact.yaw_rad);
  EXPECT_EQ(p.wheel_omega_rad_s().left, 0.0);
  EXPECT_EQ(p.encoder_ticks(), ticks_at_contact);
  EXPECT_EQ(p.linear_m_s(), 0.0);
  p.set_blocked(false);
  p.set_wheel_omega_rad_s(8.0, 8.0);
  p.advance_s(0.1);
  EXPECT_GT(p.pose().x_m - at_contact.x_m, 0.0);
}

TEST(PlantKinematics, BlockedVoltageDrivenRobotDrawsStallCurrent) {
  DiffDrivePlant p(config::kDefaultRobot);
  p.set_motor_voltage_v(12.0, 12.0);
  p.advance_s(0.3);
  p.set_blocked(true);
  p.advance_s(0.1);
  EXPECT_EQ(p.wheel_omega_rad_s().left, 0.0);
  EXPECT_TRUE(p.motor().left.current_limited);
  EXPECT_DOUBLE_EQ(p.motor().left.current_a, config::kDefaultRobot.motor.max_current_a);
}

TEST(PlantKinematics, StepDoesNotAllocate) {
  ASSERT_TRUE(core::heap_monitor_active());
  DiffDrivePlant p(config::kDefaultRobot, PlantOptions{.encoder_noise_ticks = 1.0});
  p.set_motor_voltage_v(6.0, -3.0);
  core::HeapRegion region;
  for (int i = 0; i < 1000; ++i)
    p.step(1e-3);
  p.advance_s(0.5);
  EXPECT_EQ(region.allocations(), 0U);
}

TEST(PlantKinematics, AdvanceSplitsIntoEqualSubsteps) {
  DiffDrivePlant a = kinematic_plant({0, 0, 0});
  DiffDrivePlant b = kinematic_plant({0, 0, 0});
  a.set_wheel_omega_rad_s(3.0, 7.0);
  b.set_wheel_omega_rad_s(3.0, 7.0);
  a.advance_s(0.0105);  // 11 steps of 0.95 ms
  for (int i = 0; i < 11; ++i)
    b.step(0.0105 / 11.0);
  EXPECT_EQ(a.state(), b.state());
  EXPECT_NEAR(a.time_s(), 0.0105, 1e-15);
}

}  // namespace
}  // namespace parallax::sim
