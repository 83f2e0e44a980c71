#include <gtest/gtest.h>

#include <cmath>

#include "firmware/mapping/occupancy_grid.hpp"
#include "tests/unit/mapping/grid_test_util.hpp"

namespace parallax::mapping {
namespace {

using test::facing;
using test::frame;
using test::kDeg;
using test::make_grid;

constexpr GridPose kStart{0.012, 0.013, 0.0};

TEST(GridSectors, AWallAheadReadsItsRangeInEverySectorItSpans) {
  auto g = make_grid();
  frame(*g, kStart, 0.0, 2.0);
  const SectorRanges s = g->sectors(kStart);
  ASSERT_TRUE(s.valid);
  // Nearest cell centre of the wall at x = 2.125: 2.113 m ahead of the axle. Sectors 1
  // and 3 start at ±8°, sectors 0 and 4 at ±25°: range ≈ 2.113 / cos(edge).
  EXPECT_NEAR(s.nearest_m[2], 2.113, 0.02);
  EXPECT_NEAR(s.nearest_m[1], 2.113 / std::cos(8.0 * kDeg), 0.04);
  EXPECT_NEAR(s.nearest_m[3], 2.113 / std::cos(8.0 * kDeg), 0.04);
  EXPECT_NEAR(s.nearest_m[0], 2.113 / std::cos(25.0 * kDeg), 0.04);
  EXPECT_NEAR(s.nearest_m[4], 2.113 / std::cos(25.0 * kDeg), 0.04);
}

TEST(GridSectors, SectorZeroIsTheLeftAndSectorFourTheRight) {
  for (const double side : {+1.0, -1.0}) {
    auto g = make_grid();
    // An obstacle 2 m from the eye at ±60°, seen while facing it.
    const double yaw = side * 60.0 * kDeg;
    const double ox = kStart.x_m + 2.1 * std::cos(yaw);
    const double oy = kStart.y_m + 2.1 * std::sin(yaw);
    for (int k = 0; k < 3; ++k)
      frame(*g, {kStart.x_m, kStart.y_m, yaw}, 0.1 * k, -1.0, 150.0, 169.0, 2.0);
    ASSERT_TRUE(g->occupied_at(ox, oy));
    const SectorRanges s = g->sectors(kStart);  // facing +x again
    const std::size_t expect = side > 0 ? 0 : 4;
    for (std::size_t k = 0; k < kGridSectors; ++k) {
      if (k == expect)
        EXPECT_NEAR(s.nearest_m[k], 2.1, 0.05) << "side " << side;
      else
        EXPECT_DOUBLE_EQ(s.nearest_m[k], 5.0) << "sector " << k << " side " << side;
    }
  }
}

TEST(GridSectors, ObstaclesBehindTheWideFieldOrBeyondTheRangeAreNotInAnySector) {
  auto g = make_grid();
  // Seen facing backwards at 2 m (bearing 180° once facing forward) and far ahead.
  frame(*g, {kStart.x_m, kStart.y_m, 180.0 * kDeg}, 0.0, -1.0, 150.0, 169.0, 2.0);
  const SectorRanges s = g->sectors(kStart);
  for (const double d : s.nearest_m)
    EXPECT_DOUBLE_EQ(d, 5.0);
  GridConfig c;
  c.sector_max_range_m = 1.5;
  auto near = make_grid(c);
  frame(*near, kStart, 0.0, 2.0);
  for (const double d : near->sectors(kStart).nearest_m)
    EXPECT_DOUBLE_EQ(d, 1.5);
}

TEST(GridSectors, SectorCentresFollowTheConfiguredEdges) {
  auto g = make_grid();
  EXPECT_NEAR(g->sector_centre_rad(0), 62.5 * kDeg, 1e-12);
  EXPECT_NEAR(g->sector_centre_rad(2), 0.0, 1e-12);
  EXPECT_NEAR(g->sector_centre_rad(4), -62.5 * kDeg, 1e-12);
  EXPECT_NEAR(g->sector_centre_rad(99), -62.5 * kDeg, 1e-12);
}

TEST(GridSectors, TheRangeIsFromTheAxleCentreToTheNearestOccupiedCell) {
  auto g = make_grid();
  const GridPose p = facing(1.0, 1.0, 30.0 * kDeg, 1.2, g->config().mount_forward_m);
  frame(*g, p, 0.0, -1.0, 150.0, 169.0, 1.2);
  const SectorRanges s = g->sectors(p);
  EXPECT_NEAR(s.nearest_m[2], 1.3, 0.04);  // 1.2 m from the eye + 0.1 m mount
}

}  // namespace
}  // namespace parallax::mapping
