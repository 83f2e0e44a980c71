// LocalMap sequences grid → sectors → subgoal: these tests check the sequencing and the
// target rule (subgoal only when the straight way is blocked), not the parts themselves.
#include "firmware/mapping/local_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "firmware/core/heap_monitor.hpp"
#include "tests/unit/mapping/grid_test_util.hpp"

namespace parallax::mapping {
namespace {

using test::wall_ahead;

CameraReadings nothing_seen() {
  return wall_ahead(0.0);
}

TEST(LocalMap, FreeWayTargetsTheGoal) {
  auto map = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, true, 0.0));
  const LocalMapView& v = map->update(nothing_seen(), {0.0, 0.0, 0.0}, 0.0, 3.0, 0.0);
  EXPECT_FALSE(v.subgoal_active);
  EXPECT_EQ(v.plan.status, PlanStatus::kStraight);
  EXPECT_DOUBLE_EQ(v.target_x_m, 3.0);
  EXPECT_DOUBLE_EQ(v.target_y_m, 0.0);
  for (double d : v.sectors.nearest_m)
    EXPECT_DOUBLE_EQ(d, map->grid().config().sector_max_range_m);
}

TEST(LocalMap, BlockedWayTargetsASubgoalBesideTheWall) {
  auto map = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, true, 0.0));
  const CameraReadings wall = wall_ahead(1.5);
  const LocalMapView& v = map->update(wall, {0.0, 0.0, 0.0}, 0.0, 4.0, 0.0);
  ASSERT_TRUE(v.subgoal_active) << to_string(v.plan.status);
  // The subgoal is not the goal, and it is off the straight line (around the wall's end).
  EXPECT_GT(std::hypot(v.target_x_m - 4.0, v.target_y_m), 0.5);
  EXPECT_GT(std::fabs(v.target_y_m), 0.2);
  // The centre sector sees the wall: about 1.5 m + the eye's offset from the axle.
  EXPECT_LT(v.sectors.nearest_m[2], 2.0);
  EXPECT_EQ(map->counters().subgoal_frames, 1U);
}

TEST(LocalMap, SubgoalOffKeepsTheGoal) {
  auto map = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, false, 0.0));
  const LocalMapView& v = map->update(wall_ahead(1.5), {0.0, 0.0, 0.0}, 0.0, 4.0, 0.0);
  EXPECT_FALSE(v.subgoal_active);
  EXPECT_EQ(v.plan.status, PlanStatus::kNoMap);
  EXPECT_DOUBLE_EQ(v.target_x_m, 4.0);
  EXPECT_LT(v.sectors.nearest_m[2], 2.0);
}

TEST(LocalMap, NonFiniteGoalIsAFailureNotASubgoal) {
  auto map = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, true, 0.0));
  const LocalMapView& v = map->update(wall_ahead(1.5), {0.0, 0.0, 0.0}, 0.0, NAN, 0.0);
  EXPECT_FALSE(v.subgoal_active);
  EXPECT_EQ(v.plan.status, PlanStatus::kBadInput);
  EXPECT_EQ(map->counters().plan_failures, 1U);
}

TEST(LocalMap, ResetForgetsTheWall) {
  auto map = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, true, 0.0));
  (void)map->update(wall_ahead(1.5), {0.0, 0.0, 0.0}, 0.0, 4.0, 0.0);
  map->reset();
  CameraReadings none;  // no reading at all: nothing cleared, nothing added
  const LocalMapView& v = map->update(none, {0.0, 0.0, 0.0}, 0.1, 4.0, 0.0);
  EXPECT_FALSE(v.subgoal_active);
  EXPECT_GE(v.sectors.nearest_m[2], 4.99);
}

TEST(LocalMap, UpdateDoesNotAllocate) {
  auto map = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, true, 0.0));
  const CameraReadings wall = wall_ahead(1.5);
  ASSERT_TRUE(core::heap_monitor_active());
  const core::HeapRegion region;
  for (int i = 0; i < 20; ++i)
    (void)map->update(wall, {0.01 * i, 0.0, 0.0}, 0.1 * i, 4.0, 0.0);
  EXPECT_EQ(region.allocations(), 0U);
}

}  // namespace
}  // namespace parallax::mapping

namespace parallax::mapping {
namespace {

// Bad input of every kind reaches the state as finite numbers, counted per reason.
TEST(LocalMap, BadDepthsAnOdometryJumpAndAGoalInAWallAreCountedAndNeverNaN) {
  auto map = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, true, 0.06));
  CameraReadings bad = wall_ahead(1.5);
  bad.add_band(10.0F, 12.0F, NAN);
  bad.add_band(20.0F, 22.0F, INFINITY);
  bad.add_box(100.0F, 120.0F, -1.0F);
  bad.add_box(NAN, 120.0F, 2.0F);
  auto finite = [](const LocalMapView& v) {
    bool ok = std::isfinite(v.target_x_m) && std::isfinite(v.target_y_m);
    for (double d : v.sectors.nearest_m)
      ok = ok && std::isfinite(d);
    return ok;
  };
  EXPECT_TRUE(finite(map->update(bad, {0.0, 0.0, 0.0}, 0.0, 4.0, 0.0)));
  const GridCounters& g = map->grid().counters();
  EXPECT_EQ(g.nonfinite_depth, 2U);  // the band's NaN and inf
  EXPECT_EQ(g.negative_depth, 1U);   // the box at −1 m
  EXPECT_EQ(g.bad_column, 1U);       // the box's NaN column
  // The goal inside the wall: the planner aims at the nearest free cell instead.
  const LocalMapView& v = map->update(wall_ahead(1.5), {0.0, 0.0, 0.0}, 0.1, 1.62, 0.0);
  EXPECT_TRUE(finite(v));
  EXPECT_GE(map->planner().counters().goal_relocated, 1U);
  // An odometry jump of 5 m resets the grid (counted); the view stays finite.
  EXPECT_TRUE(finite(map->update(wall_ahead(1.5), {5.0, 0.0, 0.0}, 0.2, 4.0, 0.0)));
  EXPECT_EQ(g.odometry_jumps, 1U);
  // A goal far off the window is projected onto it.
  EXPECT_TRUE(finite(map->update(wall_ahead(1.5), {5.0, 0.0, 0.0}, 0.3, 500.0, 0.0)));
  EXPECT_GE(map->planner().counters().goal_projected, 1U);
}

}  // namespace
}  // namespace parallax::mapping
