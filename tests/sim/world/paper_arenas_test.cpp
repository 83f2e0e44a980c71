// The paper's arenas: stated sizes, obstacle counts and goal offsets; feasible; obstacles
// between start and goal.
#include <gtest/gtest.h>

#include "sim_hal/world/grid_planner.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/paper_arenas.hpp"
#include "sim_hal/world/validate.hpp"

namespace parallax::sim {
namespace {

int count(const World& w, ObstacleKind k) {
  int n = 0;
  for (const Obstacle& o : w.obstacles)
    n += o.kind == k;
  return n;
}

Eigen::Vector2d start_of(const World& w) {
  return {w.start.x_m, w.start.y_m};
}

TEST(PaperArenas, Paper6x6) {
  const World w = paper6x6();
  EXPECT_EQ(w.name, "paper6x6");
  EXPECT_EQ(w.size_x_m, 6.0);
  EXPECT_EQ(w.size_y_m, 6.0);
  EXPECT_EQ(w.obstacles.size(), 8u);
  EXPECT_EQ(count(w, ObstacleKind::kPerson), 6);
  EXPECT_TRUE((w.goal_m - start_of(w)).isApprox(Eigen::Vector2d(5, 5)));
}

TEST(PaperArenas, Paper7x10) {
  const World w = paper7x10();
  EXPECT_EQ(w.name, "paper7x10");
  // The paper's 7 m x 10 m is the start-to-goal extent; the room adds 0.5 m on each side.
  EXPECT_EQ(w.size_x_m, 8.0);
  EXPECT_EQ(w.size_y_m, 11.0);
  EXPECT_EQ(w.obstacles.size(), 12u);
  EXPECT_EQ(count(w, ObstacleKind::kPerson), 9);
  EXPECT_TRUE((w.goal_m - start_of(w)).isApprox(Eigen::Vector2d(7, 10)));
}

TEST(PaperArenas, AreValidFeasibleAndNeedADetour) {
  for (const char* name : {"paper6x6", "paper7x10"}) {
    const LoadResult r = make_world(name);
    ASSERT_TRUE(r.ok()) << r.error;
    const Validation v = validate_world(*r.world);
    ASSERT_TRUE(v.ok) << v.error;
    const double straight = (r.world->goal_m - start_of(*r.world)).norm();
    // The straight line is blocked, so the shortest path bends, but not absurdly.
    EXPECT_GT(v.plan.length_m, straight + 0.02) << name;
    EXPECT_LT(v.plan.length_m, 1.15 * straight) << name;
  }
}

TEST(PaperArenas, ObstaclesStandBetweenStartAndGoal) {
  for (const World& w : {paper6x6(), paper7x10()}) {
    const Eigen::Vector2d s = start_of(w);
    const Eigen::Vector2d d = w.goal_m - s;
    std::set<int> ids;
    for (const Obstacle& o : w.obstacles) {
      const double u = (o.position_m - s).dot(d) / d.squaredNorm();
      EXPECT_GT(u, 0.05) << w.name << " obstacle " << o.id;
      EXPECT_LT(u, 0.95) << w.name << " obstacle " << o.id;
      EXPECT_GT(o.id, 0);
      EXPECT_TRUE(ids.insert(o.id).second);
    }
  }
}

TEST(PaperArenas, StartAndGoalKeepHalfAMetreFromTheWalls) {
  for (const World& w : {paper6x6(), paper7x10()}) {
    for (const Eigen::Vector2d& p : {start_of(w), w.goal_m}) {
      EXPECT_GE(std::min({p.x(), w.size_x_m - p.x(), p.y(), w.size_y_m - p.y()}), 0.5 - 1e-12);
    }
  }
}

}  // namespace
}  // namespace parallax::sim
