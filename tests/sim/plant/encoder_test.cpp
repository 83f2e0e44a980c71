// Encoder counts: quantised wheel angle without noise, repeatable noise with a seed, and a
// 32-bit counter that wraps like the hardware's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/plant/diff_drive_plant.hpp"
#include "sim_hal/plant/encoder.hpp"

namespace parallax::sim {
namespace {

const double kTicksPerRad =
    config::kDefaultRobot.chassis.encoder_ticks_per_rev / (2.0 * std::numbers::pi);

TEST(PlantEncoder, TicksEqualAngleTimesTicksPerRev) {
  PlantOptions o;
  o.mode = InputMode::kWheelSpeed;
  DiffDrivePlant p(config::kDefaultRobot, o);
  EXPECT_EQ(p.encoder_ticks().left, 0);
  p.set_wheel_omega_rad_s(7.3, -2.9);
  for (int i = 1; i <= 3000; ++i) {
    p.step(1e-3);
    const auto angle = p.wheel_angle_rad();
    ASSERT_EQ(p.encoder_ticks().left,
              static_cast<std::int32_t>(std::floor(angle.left * kTicksPerRad)));
    ASSERT_EQ(p.encoder_ticks().right,
              static_cast<std::int32_t>(std::floor(angle.right * kTicksPerRad)));
    if (i == 1500) p.set_wheel_omega_rad_s(-4.1, 11.7);  // after 1.5 s
  }
  // And the angle is the integral of the imposed speeds.
  EXPECT_NEAR(p.wheel_angle_rad().left, 1.5 * 7.3 - 1.5 * 4.1, 1e-9);
  EXPECT_NEAR(p.encoder_ticks().right, (1.5 * -2.9 + 1.5 * 11.7) * kTicksPerRad, 1.0);
}

std::vector<std::int32_t> noisy_run(std::uint64_t seed) {
  PlantOptions o;
  o.mode = InputMode::kWheelSpeed;
  o.encoder_noise_ticks = 2.0;
  o.seed = seed;
  DiffDrivePlant p(config::kDefaultRobot, o);
  p.set_wheel_omega_rad_s(5.0, -5.0);
  std::vector<std::int32_t> ticks;
  for (int i = 0; i < 2000; ++i) {
    p.step(1e-3);
    ticks.push_back(p.encoder_ticks().left);
    ticks.push_back(p.encoder_ticks().right);
  }
  return ticks;
}

TEST(PlantEncoder, SeededNoiseIsRepeatable) {
  const auto a = noisy_run(7);
  EXPECT_EQ(a, noisy_run(7));
  EXPECT_NE(a, noisy_run(8));
}

TEST(PlantEncoder, NoiseHasTheConfiguredSpread) {
  PlantOptions o;
  o.mode = InputMode::kWheelSpeed;
  o.encoder_noise_ticks = 2.0;
  DiffDrivePlant p(config::kDefaultRobot, o);
  p.set_wheel_omega_rad_s(5.0, 0.0);
  double sum = 0.0;
  double sum2 = 0.0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    p.step(1e-3);
    // Residual against the noiseless count (+0.5: floor's mean offset).
    const double e = p.encoder_ticks().left - (p.wheel_angle_rad().left * kTicksPerRad - 0.5);
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / kN;
  const double sd = std::sqrt(sum2 / kN - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(sd, std::sqrt(4.0 + 1.0 / 12.0), 0.1);  // noise and quantisation add up
}

TEST(PlantEncoder, CounterWrapsAt32Bits) {
  Encoder e(4096, 0.0, 1);
  const double rad_per_tick = 2.0 * std::numbers::pi / 4096.0;
  EXPECT_EQ(e.sample((2147483647.0 + 0.5) * rad_per_tick), 2147483647);
  EXPECT_EQ(e.sample((2147483648.0 + 0.5) * rad_per_tick), -2147483647 - 1);
  EXPECT_EQ(e.sample((-2147483649.0 + 0.5) * rad_per_tick), 2147483647);
  // Differences across the wrap are still right (how consumers use the counter).
  const auto before = static_cast<std::uint32_t>(e.sample((2147483640.0 + 0.5) * rad_per_tick));
  const auto after = static_cast<std::uint32_t>(e.sample((2147483650.0 + 0.5) * rad_per_tick));
  EXPECT_EQ(static_cast<std::int32_t>(after - before), 10);
}

}  // namespace
}  // namespace parallax::sim
