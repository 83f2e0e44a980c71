#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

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

TEST(GridSectors, NearestOccupiedIsTheDistanceToTheNearestOccupiedCellCentreWithinTheRadius) {
  auto g = make_grid();
  frame(*g, kStart, 0.0, -1.0, 150.0, 169.0, 2.0);  // cells at x ∈ [2.10, 2.15), y ≈ 0
  ASSERT_TRUE(g->occupied_at(2.125, 0.025));
  // From a point 0.5 m in front of the hit cells: 0.5 m to their centre row.
  EXPECT_NEAR(g->nearest_occupied_m(1.625, 0.025, 1.0), 0.5, 1e-9);
  EXPECT_NEAR(g->nearest_occupied_m(1.625, 0.025, 0.4), 0.4, 1e-12);  // none within 0.4 m
  EXPECT_NEAR(g->nearest_occupied_m(2.125, 0.025, 1.0), 0.0, 1e-9);   // inside it
  EXPECT_DOUBLE_EQ(g->nearest_occupied_m(-0.375, 0.025, 9.0), 2.0);   // 2.5 m away; radius 2 m
  EXPECT_DOUBLE_EQ(g->nearest_occupied_m(50.0, 0.0, 1.0), 1.0);       // off the window
  EXPECT_DOUBLE_EQ(g->nearest_occupied_m(1.0, std::nan(""), 1.0), 1.0);
  EXPECT_DOUBLE_EQ(g->nearest_occupied_m(1.0, 0.0, std::nan("")), 0.0);
}

// The reference: every window cell through the public queries, bearing by atan2.
std::array<double, kGridSectors> brute_force_sectors(const OccupancyGrid& g, const GridPose& p) {
  const GridConfig& c = g.config();
  std::array<double, kGridSectors> out{};
  out.fill(c.sector_max_range_m);
  for (int ly = 0; ly < kGridSideCells; ++ly) {
    for (int lx = 0; lx < kGridSideCells; ++lx) {
      const double x = g.min_x_m() + (lx + 0.5) * c.resolution_m;
      const double y = g.min_y_m() + (ly + 0.5) * c.resolution_m;
      if (!g.occupied_at(x, y)) continue;
      const double r = std::hypot(x - p.x_m, y - p.y_m);
      if (r > c.sector_max_range_m) continue;
      const double b = std::remainder(std::atan2(y - p.y_m, x - p.x_m) - p.yaw_rad,
                                      2.0 * 3.14159265358979323846);
      for (std::size_t k = 0; k < kGridSectors; ++k)
        if (b <= c.sector_edges_rad[k] && b > c.sector_edges_rad[k + 1])
          out[k] = std::min(out[k], r);
    }
  }
  return out;
}

TEST(GridSectors, AgreeWithABruteForceScanOfEveryCellAfterTheWindowHasWrapped) {
  auto g = make_grid();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  GridPose p{0.3, -0.2, 0.4};
  double t = 0.0;
  int compared = 0;
  for (int k = 0; k < 400; ++k, t += 0.1) {
    g->begin_frame();
    for (int u = 0; u < 320; u += 2)
      (void)g->add_band_column(u, u + 1, unit(rng) < 0.3 ? 0.0 : 0.3 + 4.5 * unit(rng));
    p.x_m += 0.05 * std::cos(p.yaw_rad);
    p.y_m += 0.05 * std::sin(p.yaw_rad);
    p.yaw_rad += 0.3 * (unit(rng) - 0.45);
    g->integrate(p, t);
    if (k % 40 != 39) continue;
    const GridPose q{p.x_m + unit(rng) - 0.5, p.y_m + unit(rng) - 0.5, 6.0 * unit(rng) - 3.0};
    const SectorRanges s = g->sectors(q);
    ASSERT_TRUE(s.valid);
    const auto ref = brute_force_sectors(*g, q);
    for (std::size_t i = 0; i < kGridSectors; ++i)
      EXPECT_NEAR(s.nearest_m[i], ref[i], 1e-9) << "frame " << k << " sector " << i;
    ++compared;
  }
  EXPECT_EQ(compared, 10);
  EXPECT_GT(g->occupied_cells(), 100);
  EXPECT_NE(g->origin_ix() % kGridSideCells, 0);  // the storage wraps inside the rows
}

}  // namespace
}  // namespace parallax::mapping
