// The grid's snapshots (cadence, capacity, no allocation) and its files (the PGM's bytes and
// the sidecar's placement, read back and compared with the grid).
#include "firmware/mapping/grid_snapshot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "tests/unit/mapping/grid_test_util.hpp"

namespace parallax::mapping {
namespace {

using test::wall_ahead;

std::unique_ptr<OccupancyGrid> grid_with_wall(const GridPose& pose) {
  auto g = std::make_unique<OccupancyGrid>(grid_config_for(config::kDefaultRobot));
  for (int i = 0; i < 5; ++i) {
    g->begin_frame();
    g->add_readings(wall_ahead(1.5));
    g->integrate(pose, 0.1 * i);
  }
  return g;
}

TEST(GridSnapshots, TakenEveryPeriodAfterTheFirstFrame) {
  auto g = grid_with_wall({0.0, 0.0, 0.0});
  auto shots = std::make_unique<GridSnapshots>(10.0);
  std::vector<double> taken;
  for (int k = 0; k <= 350; ++k) {  // 35 s of frames at 10 Hz, starting at 2 s
    const double t = 2.0 + 0.1 * k;
    if (shots->after_frame(*g, t, {0.0, 0.0, 0.0})) taken.push_back(t);
  }
  ASSERT_EQ(taken.size(), 3U);
  EXPECT_NEAR(taken[0], 12.0, 1e-9);
  EXPECT_NEAR(taken[1], 22.0, 1e-9);
  EXPECT_NEAR(taken[2], 32.0, 1e-9);
  ASSERT_EQ(shots->count(), 3U);
  EXPECT_DOUBLE_EQ(shots->at(1).t_s, taken[1]);
  EXPECT_EQ(shots->missed(), 0U);
}

TEST(GridSnapshots, OffBoundedAndCountedWhenFull) {
  auto g = grid_with_wall({0.0, 0.0, 0.0});
  auto off = std::make_unique<GridSnapshots>(0.0);
  EXPECT_FALSE(off->enabled());
  EXPECT_FALSE(off->after_frame(*g, 0.0, {}));
  EXPECT_FALSE(off->after_frame(*g, 100.0, {}));
  EXPECT_EQ(off->count(), 0U);
  EXPECT_DOUBLE_EQ(std::make_unique<GridSnapshots>(0.2)->every_s(), kMinGridSnapshotEvery_s);

  auto shots = std::make_unique<GridSnapshots>(1.0);
  ASSERT_TRUE(core::heap_monitor_active());
  const core::HeapRegion region;
  for (int k = 0; k <= 400; ++k)  // 40 s at 1 s cadence: 40 due, 16 kept
    (void)shots->after_frame(*g, 0.1 * k, {0.0, 0.0, 0.0});
  EXPECT_FALSE(shots->after_frame(*g, std::nan(""), {}));
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(shots->count(), kMaxGridSnapshots);
  EXPECT_EQ(shots->missed(), 40U - kMaxGridSnapshots);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(GridFiles, PgmHoldsEveryCellNorthUp) {
  const GridPose pose{1.0, 2.0, 0.5};
  auto g = grid_with_wall(pose);
  auto s = std::make_unique<GridSnapshot>();
  ASSERT_TRUE(take_grid_snapshot(*g, 0.4, pose, *s));
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "parallax_grid_files_test";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(write_grid_files(dir.c_str(), "grid_end", *s, 0.1, "end"));

  const std::string pgm = slurp((dir / "grid_end.pgm").string());
  const std::string header = "P5\n200 200\n255\n";
  ASSERT_EQ(pgm.size(), header.size() + static_cast<std::size_t>(kGridCells));
  EXPECT_EQ(pgm.substr(0, header.size()), header);
  int mismatches = 0;
  int occupied = 0;
  for (int r = 0; r < kGridSideCells; ++r) {
    for (int c = 0; c < kGridSideCells; ++c) {
      const auto px = static_cast<unsigned char>(
          pgm[header.size() + static_cast<std::size_t>(r * kGridSideCells + c)]);
      const int units = static_cast<int>(px) - 128;
      mismatches += units != g->cell_units(c, kGridSideCells - 1 - r) ? 1 : 0;
      occupied += units >= g->occupied_units() ? 1 : 0;
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(occupied, g->occupied_cells());
  EXPECT_GT(occupied, 0);
  // The wall is 1.5 m ahead of the eye along yaw 0.5: its cell is occupied in the file too.
  const double eye = 1.5 + g->config().mount_forward_m;
  const double wx = pose.x_m + eye * std::cos(pose.yaw_rad);
  const double wy = pose.y_m + eye * std::sin(pose.yaw_rad);
  ASSERT_TRUE(g->occupied_at(wx, wy));
  const int c = static_cast<int>(std::floor(wx / s->resolution_m)) - s->origin_ix;
  const int r =
      kGridSideCells - 1 - (static_cast<int>(std::floor(wy / s->resolution_m)) - s->origin_iy);
  const auto px = static_cast<unsigned char>(
      pgm[header.size() + static_cast<std::size_t>(r * kGridSideCells + c)]);
  EXPECT_GE(static_cast<int>(px) - 128, g->occupied_units());

  const std::string json = slurp((dir / "grid_end.json").string());
  EXPECT_NE(json.find("\"format\": \"parallax-grid 1\""), std::string::npos);
  EXPECT_NE(json.find("\"pgm\": \"grid_end.pgm\""), std::string::npos);
  EXPECT_NE(json.find("\"kind\": \"end\""), std::string::npos);
  EXPECT_NE(json.find("\"mission_t_s\": 0.3000"), std::string::npos);
  char origin[96];
  std::snprintf(origin, sizeof origin, "\"origin_m\": [%.6f, %.6f]", g->min_x_m(), g->min_y_m());
  EXPECT_NE(json.find(origin), std::string::npos) << json;
  EXPECT_FALSE(write_grid_files((dir / "no_such_dir").c_str(), "x", *s, 0.0, "end"));
}

}  // namespace
}  // namespace parallax::mapping
