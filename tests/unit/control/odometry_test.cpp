#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "firmware/control/diff_drive_kinematics.hpp"
#include "firmware/control/odometry.hpp"

namespace parallax::control {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Odometry, StraightLine) {
  const Pose2 p = integrate_arc({1, 2, kPi / 2}, 0.5, 0.5, 0.3);
  EXPECT_NEAR(p.x_m, 1.0, 1e-12);
  EXPECT_NEAR(p.y_m, 2.5, 1e-12);
  EXPECT_NEAR(p.yaw_rad, kPi / 2, 1e-12);
}

TEST(Odometry, ArcInOneStepIsExact) {
  // Quarter circle of radius 1 m to the left: left wheel on r=0.85, right on r=1.15.
  const double q = kPi / 2;
  const Pose2 p = integrate_arc({0, 0, 0}, 0.85 * q, 1.15 * q, 0.3);
  EXPECT_NEAR(p.x_m, 1.0, 1e-12);
  EXPECT_NEAR(p.y_m, 1.0, 1e-12);
  EXPECT_NEAR(p.yaw_rad, q, 1e-12);
}

TEST(Odometry, SpinInPlaceAndWrap) {
  const double d = 0.15 * kPi;  // each wheel travels half a turn of the track circle
  const Pose2 p = integrate_arc({0, 0, 0.9 * kPi}, -d, d, 0.3);
  EXPECT_NEAR(p.x_m, 0.0, 1e-12);
  EXPECT_NEAR(p.y_m, 0.0, 1e-12);
  EXPECT_NEAR(p.yaw_rad, wrap_angle_rad(1.9 * kPi), 1e-12);
  EXPECT_LE(p.yaw_rad, kPi);
  EXPECT_GT(p.yaw_rad, -kPi);
}

TEST(Odometry, TicksAcrossInt32WrapAndManySmallStepsMatchOneBigArc) {
  Odometry odo({0.05, 0.30, 4096});
  const std::int32_t l0 = INT32_MAX - 1000;
  const std::int32_t r0 = INT32_MAX - 50;
  odo.reset({0, 0, 0}, l0, r0);
  // 100 steps of 30 / 40 ticks: a constant-curvature arc, crossing the wrap.
  std::int64_t l = l0;
  std::int64_t r = r0;
  for (int i = 0; i < 100; ++i) {
    l += 30;
    r += 40;
    odo.update(static_cast<std::int32_t>(static_cast<std::uint32_t>(l)),
               static_cast<std::int32_t>(static_cast<std::uint32_t>(r)));
  }
  const double m_per_tick = 2 * kPi * 0.05 / 4096;
  const Pose2 one = integrate_arc({0, 0, 0}, 3000 * m_per_tick, 4000 * m_per_tick, 0.30);
  EXPECT_NEAR(odo.pose().x_m, one.x_m, 1e-9);
  EXPECT_NEAR(odo.pose().y_m, one.y_m, 1e-9);
  EXPECT_NEAR(odo.pose().yaw_rad, one.yaw_rad, 1e-9);
  EXPECT_NEAR(odo.distance_m(), 3500 * m_per_tick, 1e-9);
}

TEST(Kinematics, RoundTripAndLimits) {
  const KinematicLimits lim;
  const WheelSpeeds w = to_wheels({0.4, 1.0}, 0.05, 0.30);
  EXPECT_NEAR(w.left_rad_s, (0.4 - 0.15) / 0.05, 1e-12);
  EXPECT_NEAR(w.right_rad_s, (0.4 + 0.15) / 0.05, 1e-12);
  const BodyVelocity b = to_body(w, 0.05, 0.30);
  EXPECT_NEAR(b.v_m_s, 0.4, 1e-12);
  EXPECT_NEAR(b.omega_rad_s, 1.0, 1e-12);
  const BodyVelocity c = clamp_velocity({3.0, -9.0}, lim);
  EXPECT_DOUBLE_EQ(c.v_m_s, 0.5);
  EXPECT_DOUBLE_EQ(c.omega_rad_s, -2.0);
  const BodyVelocity n = clamp_velocity({NAN, INFINITY}, lim);
  EXPECT_EQ(n.v_m_s, 0.0);
  EXPECT_EQ(n.omega_rad_s, 0.0);
  KinematicLimits tight = lim;
  tight.max_wheel_rad_s = 5.0;
  const BodyVelocity s = clamp_velocity({0.5, 2.0}, tight);  // wheels would need 16 rad/s
  const WheelSpeeds ws = to_wheels(s, 0.05, 0.30);
  EXPECT_NEAR(std::max(std::fabs(ws.left_rad_s), std::fabs(ws.right_rad_s)), 5.0, 1e-12);
  EXPECT_NEAR(s.omega_rad_s / s.v_m_s, 4.0, 1e-12);  // curvature kept
}

TEST(Kinematics, RampRespectsAccelerationLimits) {
  const KinematicLimits lim;
  BodyVelocity v{};
  for (int i = 0; i < 10; ++i)
    v = ramp_velocity(v, {0.5, -2.0}, lim, 0.01);
  EXPECT_NEAR(v.v_m_s, 0.1, 1e-12);         // 1 m/s² × 0.1 s
  EXPECT_NEAR(v.omega_rad_s, -0.6, 1e-12);  // 6 rad/s² × 0.1 s
  for (int i = 0; i < 100; ++i)
    v = ramp_velocity(v, {0.5, -2.0}, lim, 0.01);
  EXPECT_DOUBLE_EQ(v.v_m_s, 0.5);
  EXPECT_DOUBLE_EQ(v.omega_rad_s, -2.0);
}

}  // namespace
}  // namespace parallax::control
