// The grid fed by an ideal stereo band in a world of cylinders: every image column's depth
// is the exact ray–circle intersection. Checks the whole geometry (column → bearing, eye
// mount, odometry frame, sector order) against the world's truth while the robot drives.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "firmware/mapping/occupancy_grid.hpp"
#include "tests/unit/mapping/grid_test_util.hpp"
#include "tests/unit/mapping/ideal_world.hpp"

namespace parallax::mapping {
namespace {

using test::make_grid;
using test::Post;

// The true five sectors: the nearest boundary point of any circle, sampled every ~5 mm.
// widen_m > 0 widens each sector by the bearing a lateral error of widen_m makes at the
// point's range: a hit is placed at its ray bin's centre (up to 1 px, 2 cm at 4.6 m, off)
// in a cell whose centre is up to 3.5 cm from it, so near a sector edge a cell of the
// neighbouring sector's surface can count.
std::array<double, kGridSectors> true_sectors(const std::vector<Post>& world, const GridPose& p,
                                              const GridConfig& cfg, double widen_m) {
  std::array<double, kGridSectors> out{};
  out.fill(cfg.sector_max_range_m);
  for (const Post& c : world) {
    for (int k = 0; k < 400; ++k) {
      const double a = 2.0 * 3.14159265358979323846 * k / 400.0;
      const double x = c.x_m + c.r_m * std::cos(a) - p.x_m;
      const double y = c.y_m + c.r_m * std::sin(a) - p.y_m;
      const double r = std::hypot(x, y);
      const double b = std::remainder(std::atan2(y, x) - p.yaw_rad, 2.0 * 3.14159265358979323846);
      const double delta = std::atan(widen_m / std::max(r, 0.05));
      for (std::size_t s = 0; s < kGridSectors; ++s)
        if (b <= cfg.sector_edges_rad[s] + delta && b > cfg.sector_edges_rad[s + 1] - delta &&
            r < out[s])
          out[s] = r;
    }
  }
  return out;
}

TEST(GridIdealWorld, SectorsNeverReadNearerThanTheWorldAndTheCentreSectorMatchesIt) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Post> world;
  for (int k = 0; k < 14; ++k) {
    const double side = k % 2 == 0 ? 1.0 : -1.0;
    world.push_back(
        {1.0 + 7.0 * unit(rng), side * (0.7 + 1.5 * unit(rng)), 0.07 + 0.2 * unit(rng)});
  }
  world.push_back({9.5, 0.2, 0.3});  // the end of the corridor, ahead on the path
  auto g = make_grid();
  const GridConfig& cfg = g->config();
  GridPose p{0.0, 0.0, 0.0};
  int centre_checked = 0;
  int side_remembered = 0;
  for (int k = 0; k < 260; ++k) {
    p.yaw_rad = 0.35 * std::sin(0.05 * k);  // weaving, so the camera sweeps the sides
    p.x_m += 0.03 * std::cos(p.yaw_rad);
    p.y_m += 0.03 * std::sin(p.yaw_rad) * 0.2;  // mostly along the corridor's axis
    g->begin_frame();
    test::ideal_band(world, cfg, p,
                     [&](int u, double depth_m) { (void)g->add_band_column(u, u, depth_m); });
    g->integrate(p, 0.1 * k);
    const SectorRanges s = g->sectors(p);
    ASSERT_TRUE(s.valid);
    const auto truth = true_sectors(world, p, cfg, 0.0);
    const auto wide = true_sectors(world, p, cfg, 0.06);
    const auto narrow = true_sectors(world, p, cfg, -0.06);
    for (std::size_t i = 0; i < kGridSectors; ++i) {
      // A hit cell's centre lies within res·√2/2 of the surface point it holds.
      EXPECT_GE(s.nearest_m[i], wide[i] - 0.036) << "frame " << k << " sector " << i;
    }
    // The centre sector is in view: its nearest surface, unless that lies within a placement
    // error of the sector's edge, is seen.
    if (narrow[2] < 3.5 && narrow[2] > 0.6) {
      EXPECT_LE(s.nearest_m[2], narrow[2] + 0.036) << "frame " << k;
      EXPECT_NEAR(s.nearest_m[2], truth[2], 0.08) << "frame " << k;
      ++centre_checked;
    }
    // Out of the camera's ±35°, yet in the ±100° sectors: only the grid knows it.
    if (truth[0] < 1.0 && s.nearest_m[0] < 1.2) ++side_remembered;
    if (truth[4] < 1.0 && s.nearest_m[4] < 1.2) ++side_remembered;
    if (HasFailure()) break;
  }
  RecordProperty("centre_checked", centre_checked);
  RecordProperty("side_remembered", side_remembered);
  EXPECT_GT(centre_checked, 5);
  EXPECT_GT(side_remembered, 20);
}

}  // namespace
}  // namespace parallax::mapping
