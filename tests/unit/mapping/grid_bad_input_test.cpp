#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "firmware/mapping/occupancy_grid.hpp"
#include "tests/unit/mapping/grid_test_util.hpp"

namespace parallax::mapping {
namespace {

using test::frame;
using test::make_grid;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr GridPose kStart{0.012, 0.013, 0.0};

void expect_sane(const SectorRanges& s, double max_range_m) {
  for (const double d : s.nearest_m) {
    EXPECT_TRUE(std::isfinite(d));
    EXPECT_GE(d, 0.0);
    EXPECT_LE(d, max_range_m);
  }
}

TEST(GridBadInput, NonFiniteAndNegativeDepthsAreCountedAndIgnored) {
  auto g = make_grid();
  EXPECT_FALSE(g->add_band_column(100, 101, kNan));
  EXPECT_FALSE(g->add_band_column(100, 101, kInf));
  EXPECT_FALSE(g->add_box(100, 120, -kInf));
  EXPECT_FALSE(g->add_band_column(100, 101, -0.5));
  EXPECT_FALSE(g->add_box(100, 120, 0.0));  // a box needs a depth
  EXPECT_FALSE(g->add_box(100, 120, -2.0));
  EXPECT_TRUE(g->add_band_column(100, 101, 0.0));  // the band's "nothing there"
  EXPECT_EQ(g->counters().nonfinite_depth, 3U);
  EXPECT_EQ(g->counters().negative_depth, 3U);
  EXPECT_EQ(g->observed_rays(), 1);
  g->integrate(kStart, 0.0);
  EXPECT_EQ(g->occupied_cells(), 0);
}

TEST(GridBadInput, ColumnsOutsideTheImageOrNonFiniteAreCounted) {
  auto g = make_grid();
  EXPECT_FALSE(g->add_box(kNan, 20, 1.0));
  EXPECT_FALSE(g->add_box(400, 500, 1.0));
  EXPECT_FALSE(g->add_box(-30, -2, 1.0));
  EXPECT_FALSE(g->add_band_column(-kInf, 3, 1.0));
  EXPECT_TRUE(g->add_box(-30, 3, 1.0));  // partly inside: clipped to the image
  EXPECT_EQ(g->counters().bad_column, 4U);
  EXPECT_EQ(g->observed_rays(), 2);  // columns 0..3: rays 0 and 1 of 2 px
}

TEST(GridBadInput, ANonFinitePoseDropsTheFrameAndKeepsTheGrid) {
  auto g = make_grid();
  frame(*g, kStart, 0.0, 2.0);
  const int occupied = g->occupied_cells();
  ASSERT_GT(occupied, 0);
  frame(*g, {kNan, 0.0, 0.0}, 0.1, 1.0);
  frame(*g, {0.0, 0.0, kInf}, 0.2, 1.0);
  frame(*g, {2.0e5, 0.0, 0.0}, 0.3, 1.0);  // beyond kMaxAbsCoordinate_m
  EXPECT_EQ(g->counters().nonfinite_pose, 3U);
  EXPECT_EQ(g->counters().frames, 1U);
  EXPECT_EQ(g->occupied_cells(), occupied);
  EXPECT_EQ(g->observed_rays(), 0);  // the dropped frames' readings do not carry over
}

TEST(GridBadInput, AnOdometryJumpResetsTheGridAndIsCounted) {
  auto g = make_grid();
  frame(*g, kStart, 0.0, 2.0);
  ASSERT_TRUE(g->occupied_at(2.125, 0.0));
  frame(*g, {kStart.x_m + 0.9, kStart.y_m, 0.0}, 0.1, -1.0);  // within the bound
  EXPECT_EQ(g->counters().odometry_jumps, 0U);
  EXPECT_TRUE(g->occupied_at(2.125, 0.0));
  frame(*g, {kStart.x_m + 0.9, kStart.y_m + 1.5, 0.0}, 0.2, -1.0);  // 1.5 m in one frame
  EXPECT_EQ(g->counters().odometry_jumps, 1U);
  EXPECT_EQ(g->counters().grid_resets, 1U);
  EXPECT_EQ(g->occupied_cells(), 0);
  EXPECT_EQ(g->state_at(2.125, 0.0), CellState::kUnknown);
  EXPECT_TRUE(g->sectors({kStart.x_m + 0.9, kStart.y_m + 1.5, 0.0}).valid);
}

TEST(GridBadInput, AYawJumpResetsTheGridAndATurnWithinTheBoundDoesNot) {
  auto g = make_grid();
  frame(*g, kStart, 0.0, 2.0);
  ASSERT_GT(g->occupied_cells(), 0);
  frame(*g, {kStart.x_m, kStart.y_m, 1.4}, 0.1, -1.0);   // within 1.5 rad
  frame(*g, {kStart.x_m, kStart.y_m, 2.8}, 0.2, -1.0);   // again
  frame(*g, {kStart.x_m, kStart.y_m, -2.0}, 0.3, -1.0);  // 1.48 rad the short way round
  EXPECT_EQ(g->counters().odometry_jumps, 0U);
  EXPECT_GT(g->occupied_cells(), 0);
  frame(*g, {kStart.x_m, kStart.y_m, -0.2}, 0.4, -1.0);  // 1.8 rad
  EXPECT_EQ(g->counters().odometry_jumps, 1U);
  EXPECT_EQ(g->occupied_cells(), 0);
}

TEST(GridBadInput, APoseOffTheGridGivesInvalidFiniteSectorsAndIsCounted) {
  auto g = make_grid();
  SectorRanges s = g->sectors(kStart);  // before the first frame: no grid yet
  EXPECT_FALSE(s.valid);
  expect_sane(s, 5.0);
  frame(*g, kStart, 0.0, 2.0);
  s = g->sectors({20.0, 0.0, 0.0});
  EXPECT_FALSE(s.valid);
  expect_sane(s, 5.0);
  s = g->sectors({kNan, 0.0, 0.0});
  EXPECT_FALSE(s.valid);
  s = g->sectors({0.0, 0.0, kNan});
  EXPECT_FALSE(s.valid);
  expect_sane(s, 5.0);
  EXPECT_EQ(g->counters().pose_outside_grid, 4U);
  EXPECT_EQ(g->state_at(20.0, 0.0), CellState::kOutside);
  EXPECT_EQ(g->state_at(kNan, 0.0), CellState::kOutside);
  EXPECT_DOUBLE_EQ(g->logodds_at(kInf, 0.0), 0.0);
}

TEST(GridBadInput, TimeGoingBackOrNonFiniteIsCountedAndDoesNotDecay) {
  auto g = make_grid();
  for (int k = 0; k < 5; ++k)
    frame(*g, kStart, 10.0, -1.0, 150, 169, 2.0);
  const double l = g->logodds_at(2.125, 0.0);
  ASSERT_NEAR(l, 3.5, 1e-9);
  g->integrate(kStart, kNan);
  g->integrate(kStart, 5.0);  // back 5 s
  EXPECT_EQ(g->counters().bad_time, 2U);
  EXPECT_DOUBLE_EQ(g->logodds_at(2.125, 0.0), l);
  g->integrate(kStart, 15.0);  // decay resumes from the new time: 10 s
  EXPECT_NEAR(g->logodds_at(2.125, 0.0), l - 10.0 * g->config().decay_logodds_per_s, 1e-9);
}

TEST(GridBadInput, AnInvalidConfigurationIsSanitised) {
  GridConfig c;
  c.resolution_m = kNan;
  c.ray_count = 0;
  c.max_depth_m = -3.0;
  c.occupied_logodds = -1.0;  // would make unknown cells occupied
  c.sector_max_range_m = kInf;
  c.sector_edges_rad = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0};  // not descending
  auto g = make_grid(c);
  EXPECT_DOUBLE_EQ(g->config().resolution_m, 0.05);
  EXPECT_EQ(g->config().ray_count, 1);
  EXPECT_GT(g->config().max_depth_m, 0.0);
  EXPECT_GT(g->config().occupied_logodds, 0.0);
  EXPECT_DOUBLE_EQ(g->config().sector_max_range_m, 5.0);
  EXPECT_DOUBLE_EQ(g->config().sector_edges_rad[0], GridConfig{}.sector_edges_rad[0]);
  frame(*g, kStart, 0.0, 0.0);
  EXPECT_EQ(g->occupied_cells(), 0);
  expect_sane(g->sectors(kStart), 5.0);
}

TEST(GridBadInput, ThousandsOfFramesOfGarbageNeverCrashOrYieldNan) {
  auto g = make_grid();
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto garbage = [&](double lo, double hi) {
    const double r = unit(rng);
    if (r < 0.05) return kNan;
    if (r < 0.08) return kInf;
    if (r < 0.10) return -kInf;
    if (r < 0.15) return -1.0e12;
    if (r < 0.20) return 1.0e12;
    return lo + (hi - lo) * unit(rng);
  };
  GridPose p = kStart;
  double t = 0.0;
  for (int k = 0; k < 3000; ++k) {
    g->begin_frame();
    for (int c = 0; c < 40; ++c) {
      const double u = garbage(-50.0, 370.0);
      (void)g->add_band_column(u, u + garbage(-5.0, 5.0), garbage(-1.0, 9.0));
    }
    for (int b = 0; b < 8; ++b)
      (void)g->add_box(garbage(-50.0, 370.0), garbage(-50.0, 370.0), garbage(-1.0, 9.0));
    const double r = unit(rng);
    if (r < 0.90) {
      p.x_m += 0.1 * (unit(rng) - 0.3);
      p.y_m += 0.1 * (unit(rng) - 0.5);
      p.yaw_rad += unit(rng) - 0.5;
    } else if (r < 0.95) {
      p = {garbage(-50.0, 50.0), garbage(-50.0, 50.0), garbage(-10.0, 10.0)};
    }
    t += unit(rng) < 0.05 ? garbage(-1.0, 1.0) : 0.1;
    g->integrate(p, t);
    const SectorRanges s = g->sectors(p);
    expect_sane(s, 5.0);
    if (HasFailure()) break;
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.yaw_rad)) p = kStart;
    if (!std::isfinite(t)) t = 0.0;
  }
  const GridCounters& n = g->counters();
  EXPECT_GT(n.frames, 2000U);
  EXPECT_GT(n.nonfinite_depth, 0U);
  EXPECT_GT(n.negative_depth, 0U);
  EXPECT_GT(n.bad_column, 0U);
  EXPECT_GT(n.nonfinite_pose, 0U);
  EXPECT_GT(n.odometry_jumps, 0U);
  EXPECT_GT(n.bad_time, 0U);
}

}  // namespace
}  // namespace parallax::mapping
