#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "firmware/control/state_builder.hpp"

namespace parallax::control {
namespace {

TEST(StateBuilder, SectorsAreEqualColumnBandsLeftToRight) {
  SectorAccumulator acc({320, 0.2, 5.0, 10.0});
  EXPECT_EQ(acc.sector_of(0), 0U);
  EXPECT_EQ(acc.sector_of(63.9), 0U);
  EXPECT_EQ(acc.sector_of(64), 1U);
  EXPECT_EQ(acc.sector_of(319), 4U);
  EXPECT_EQ(acc.sector_of(-50), 0U);
  EXPECT_EQ(acc.sector_of(1e6), 4U);
}

TEST(StateBuilder, ObstacleCountsInEverySectorItOverlapsNearestWins) {
  SectorAccumulator acc({320, 0.2, 5.0, 10.0});
  acc.add(100, 200, 2.0);  // sectors 1..3
  acc.add(150, 160, 1.5);  // sector 2 only, nearer
  acc.add(300, 250, 7.0);  // beyond range → 5.0, reversed columns accepted
  const auto& d = acc.distances().nearest_m;
  EXPECT_DOUBLE_EQ(d[0], 5.0);
  EXPECT_DOUBLE_EQ(d[1], 2.0);
  EXPECT_DOUBLE_EQ(d[2], 1.5);
  EXPECT_DOUBLE_EQ(d[3], 2.0);
  EXPECT_DOUBLE_EQ(d[4], 5.0);
  acc.add(10, 20, 0.05);  // nearer than the stereo limit reads as the limit
  EXPECT_DOUBLE_EQ(acc.distances().nearest_m[0], 0.2);
}

TEST(StateBuilder, BadMeasurementsAreRejectedAndCounted) {
  SectorAccumulator acc({320, 0.2, 5.0, 10.0});
  acc.add(0, 10, NAN);
  acc.add(0, 10, -1.0);
  acc.add(NAN, 10, 1.0);
  acc.add(0, INFINITY, 1.0);
  EXPECT_EQ(acc.rejected(), 4U);
  for (const double d : acc.distances().nearest_m)
    EXPECT_DOUBLE_EQ(d, 5.0);
}

TEST(StateBuilder, GoalRelativeAndNormalisation) {
  const GoalRelative g = goal_relative({1, 1, std::numbers::pi / 2}, 4, 5);  // goal at 3, 4
  EXPECT_NEAR(g.distance_m, 5.0, 1e-12);
  EXPECT_NEAR(g.heading_error_rad, std::atan2(4, 3) - std::numbers::pi / 2, 1e-12);
  SectorDistances s;
  s.nearest_m = {5.0, 2.5, 1.0, 0.2, 5.0};
  const StateConfig c{320, 0.2, 5.0, 10.0};
  const PolicyState st = build_state(s, g, c);
  EXPECT_FLOAT_EQ(st[0], 1.0F);
  EXPECT_FLOAT_EQ(st[1], 0.5F);
  EXPECT_FLOAT_EQ(st[3], 0.04F);
  EXPECT_FLOAT_EQ(st[5], 0.5F);
  EXPECT_NEAR(st[6], g.heading_error_rad / std::numbers::pi, 1e-6);
  const PolicyState behind = build_state(s, goal_relative({0, 0, 0}, -1, -1e-9), c);
  EXPECT_NEAR(std::fabs(behind[6]), 1.0, 1e-6);  // straight behind: ±1
  const PolicyState far = build_state(s, {50.0, 0.0}, c);
  EXPECT_FLOAT_EQ(far[5], 1.0F);
  const PolicyState nan = build_state(s, {NAN, NAN}, c);
  EXPECT_FLOAT_EQ(nan[5], 1.0F);
  EXPECT_FLOAT_EQ(nan[6], 0.0F);
  // The motion state's five values stay 0 until set_closing_speeds.
  for (std::size_t i = kStateSize; i < kMotionStateSize; ++i)
    EXPECT_FLOAT_EQ(st[i], 0.0F) << i;
}

// The closing speeds follow the paper's seven values, in m/s, clamped to [0, 3]; a value
// that is not finite reads 0. The seven are not touched.
TEST(StateBuilder, ClosingSpeedsFollowThePapersSevenValues) {
  PolicyState st = build_state({}, {5.0, 0.5}, StateConfig{});
  const PolicyState before = st;
  SectorClosing c;
  c.closing_mps = {0.8, -0.5, 7.0, NAN, 1.4};
  set_closing_speeds(st, c);
  for (std::size_t i = 0; i < kStateSize; ++i)
    EXPECT_EQ(st[i], before[i]) << i;
  EXPECT_FLOAT_EQ(st[kStateSize + 0], 0.8F);
  EXPECT_FLOAT_EQ(st[kStateSize + 1], 0.0F);
  EXPECT_FLOAT_EQ(st[kStateSize + 2], static_cast<float>(kMaxClosingSpeedMps));
  EXPECT_FLOAT_EQ(st[kStateSize + 3], 0.0F);
  EXPECT_FLOAT_EQ(st[kStateSize + 4], 1.4F);
}

}  // namespace
}  // namespace parallax::control
