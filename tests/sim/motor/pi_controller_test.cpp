// The PI loop and the encoder speed estimate on their own.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/motor/motor_controller_config.hpp"
#include "sim_hal/motor/pi_controller.hpp"
#include "sim_hal/motor/speed_estimator.hpp"
#include "sim_hal/plant/dc_motor.hpp"

namespace parallax::sim {
namespace {

TEST(PiController, ProportionalPlusIntegral) {
  PiController pi({2.0, 10.0, 12.0});
  EXPECT_DOUBLE_EQ(pi.update(1.0, 0.0, 0.1), 2.0 + 1.0);  // 2·1 + 10·1·0.1
  EXPECT_DOUBLE_EQ(pi.update(1.0, 0.0, 0.1), 2.0 + 2.0);
  EXPECT_DOUBLE_EQ(pi.integral_v(), 2.0);
}

TEST(PiController, IntegralFreezesWhileSaturated) {
  PiController pi({2.0, 10.0, 12.0});
  for (int i = 0; i < 1000; ++i)
    pi.update(100.0, 0.0, 0.01);  // far beyond the supply
  EXPECT_TRUE(pi.saturated());
  EXPECT_EQ(pi.integral_v(), 0.0);
  // The error reverses: the output leaves the limit at once instead of unwinding.
  EXPECT_LT(pi.update(0.0, 1.0, 0.01), 0.0);
}

TEST(PiController, WithAPlantModelTheIntegralFollowsTheSpeedWhileSaturated) {
  PiController pi({2.0, 10.0, 12.0, 2.5});
  pi.update(100.0, 0.0, 0.01);
  for (int i = 1; i <= 10; ++i)
    pi.update(100.0, i * 1.0, 0.01);
  // ω rose by 10 rad/s under saturation: the integral holds what keeps it there, ω/K.
  EXPECT_NEAR(pi.integral_v(), 10.0 / 2.5, 1e-12);
}

TEST(PiController, ExternalCurrentLimitAlsoFreezesIt) {
  PiController pi({0.1, 10.0, 12.0});
  for (int i = 0; i < 100; ++i)
    pi.update(10.0, 0.0, 0.01, +1);
  EXPECT_EQ(pi.integral_v(), 0.0);
  pi.update(10.0, 0.0, 0.01, -1);  // the limit is on the other side: integrate
  EXPECT_GT(pi.integral_v(), 0.0);
}

TEST(PiController, GainsCancelThePlantPole) {
  const auto& m = config::kDefaultRobot.motor;
  const double k = motor_dc_gain_rad_s_per_v(m);
  const double tau = motor_time_constant_s(m, m.rotor_inertia_kg_m2);
  const PiGains g = pi_gains_first_order(k, tau, 0.03, m.supply_voltage_v);
  EXPECT_NEAR(g.kp_v_per_rad_s / g.ki_v_per_rad, tau, 1e-12);  // zero at the plant pole
  EXPECT_NEAR(g.ki_v_per_rad * k * 0.03, 1.0, 1e-12);
  const MotorControllerConfig c = motor_controller_config(config::kDefaultRobot, 0.004);
  EXPECT_EQ(c.command_timeout_ns, 200 * hal::kNsPerMs);
  EXPECT_EQ(c.feedback_period_ns, 10 * hal::kNsPerMs);
  EXPECT_EQ(c.heartbeat_period_ns, 100 * hal::kNsPerMs);
  EXPECT_DOUBLE_EQ(c.gains.kp_v_per_rad_s, g.kp_v_per_rad_s);
}

TEST(EncoderSpeedEstimator, ConstantSpeedOverTheWindow) {
  EncoderSpeedEstimator est(4096, 10 * hal::kNsPerMs);
  const double ticks_per_rad = 4096.0 / (2.0 * std::numbers::pi);
  double omega = 0.0;
  for (int ms = 0; ms <= 50; ++ms) {
    const double angle = 7.0 * ms * 1e-3;
    omega = est.update(ms * hal::kNsPerMs,
                       static_cast<std::int32_t>(std::floor(angle * ticks_per_rad)));
  }
  EXPECT_NEAR(omega, 7.0, 2.0 * std::numbers::pi / 4096.0 / 0.01);  // one tick per window
}

TEST(EncoderSpeedEstimator, CounterWrapIsASmallStep) {
  EncoderSpeedEstimator est(4096, 10 * hal::kNsPerMs);
  est.update(0, 2147483600);
  // 2147483600 + 100 wraps past 2^31 − 1 to a large negative count.
  const auto wrapped = static_cast<std::int32_t>(2147483600U + 100U);
  ASSERT_LT(wrapped, 0);
  const double omega = est.update(10 * hal::kNsPerMs, wrapped);
  EXPECT_NEAR(omega, 100.0 * 2.0 * std::numbers::pi / 4096.0 / 0.01, 1e-9);
}

}  // namespace
}  // namespace parallax::sim
