// Grid planner: lengths against closed forms, feasibility of every reported segment, and
// a clear message when there is no way through.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/grid_planner.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/occupancy_grid.hpp"
#include "sim_hal/world/paper_arenas.hpp"
#include "tests/sim/world/test_worlds.hpp"

namespace parallax::sim {
namespace {

// Shortest path from S to G around a disc (C, R) that blocks the straight line: two
// tangents and the arc between the tangent points.
double tangent_arc_length(Eigen::Vector2d s, Eigen::Vector2d g, Eigen::Vector2d c, double r) {
  const double ds = (s - c).norm();
  const double dg = (g - c).norm();
  const double angle = std::acos((s - c).dot(g - c) / (ds * dg));
  const double arc = angle - std::acos(r / ds) - std::acos(r / dg);
  return std::sqrt(ds * ds - r * r) + std::sqrt(dg * dg - r * r) + r * arc;
}

void expect_every_segment_free(const World& w, const PlanResult& p) {
  for (std::size_t i = 1; i < p.path_m.size(); ++i) {
    const Contact c =
        first_contact(w, p.path_m[i - 1], p.path_m[i], 0.0, 1.0, {}, Movers::kExclude);
    EXPECT_FALSE(c.hit) << w.name << " segment " << i << " hits obstacle " << c.obstacle_id;
  }
}

TEST(Planner, EmptyWorldPathIsTheStraightLine) {
  for (const auto& [s, g] : std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>{
           {{0.5, 0.5}, {5.5, 5.5}}, {{0.5, 3.0}, {5.5, 3.2}}, {{0.7, 0.5}, {2.0, 5.4}}}) {
    const World w = test::empty_world(6, 6, s, g);
    const PlanResult p = plan_start_to_goal(w);
    ASSERT_TRUE(p.feasible) << p.message;
    const double straight = (g - s).norm();
    EXPECT_NEAR(p.length_m, straight, 0.02 * straight);
    EXPECT_NEAR(p.length_m, straight, 1e-9);  // in fact exact: the line of sight is clear
  }
}

TEST(Planner, AroundOnePillarMatchesTheTangentArcLength) {
  struct Case {
    Eigen::Vector2d pillar;
    double radius_m;
  };
  for (const Case& k : {Case{{4.0, 3.0}, 0.15}, Case{{4.0, 3.12}, 0.25}, Case{{3.2, 2.9}, 0.40}}) {
    World w = test::empty_world(8, 6, {1, 3}, {7, 3});
    w.obstacles.push_back(make_pillar(1, k.pillar, k.radius_m, 2.0, 0));
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult p = plan_start_to_goal(w);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(p.feasible) << p.message;
    const double exact = tangent_arc_length({1, 3}, {7, 3}, k.pillar, k.radius_m + 0.20);
    const double err = (p.length_m - exact) / exact;
    std::printf(
        "pillar r=%.2f at (%.2f,%.2f): planner %.4f m, tangent-arc %.4f m, error %+.4f %%, "
        "grid %.4f m, %zu vertices, %.1f ms\n",
        k.radius_m, k.pillar.x(), k.pillar.y(), p.length_m, exact, 100 * err, p.grid_length_m,
        p.path_m.size(), ms);
    EXPECT_GE(p.length_m, exact - 1e-9);  // a feasible path cannot beat the shortest one
    EXPECT_LT(err, 0.005);
    EXPECT_GT(p.grid_length_m, p.length_m);  // smoothing shortened the octile path
    expect_every_segment_free(w, p);
  }
}

TEST(Planner, WallOfBoxesHasNoPathAndSaysSo) {
  const World w = test::wall_of_boxes(3.0);
  const PlanResult p = plan_start_to_goal(w);
  EXPECT_FALSE(p.feasible);
  EXPECT_EQ(p.message,
            "no collision-free path from start (0.5,0.5) to goal (5.5,5.5) for a 0.20 m footprint");
}

// Two boxes across the arena at y = 3 leave a gap of `gap` m centred at x = 3.
World gap_world(double gap, Eigen::Vector2d start, Eigen::Vector2d goal) {
  World w = test::empty_world(6, 6, start, goal);
  const double half = (6.0 - gap) / 4.0;  // two boxes each (6 - gap) / 2 wide
  w.obstacles.push_back(make_box(1, {half, 3}, 0.0, {half, 0.1}, 1.0, 0));
  w.obstacles.push_back(make_box(2, {6 - half, 3}, 0.0, {half, 0.1}, 1.0, 0));
  return w;
}

TEST(Planner, GapCrossedInOneStraightLineIsExact) {
  // Straight through the middle: the exact sweep decides, so 0.42 m lets the 0.40 m robot
  // through and 0.38 m does not.
  for (const double gap : {0.38, 0.42}) {
    const World w = gap_world(gap, {3, 1}, {3, 5});
    const PlanResult p = plan_start_to_goal(w);
    EXPECT_EQ(p.feasible, gap > 0.40) << "gap " << gap << ": " << p.message;
  }
}

TEST(Planner, GapNeedingTheGridIsConservative) {
  // Start and goal off to the sides: the route needs the grid, which keeps half a cell
  // diagonal (0.035 m) more on each side, so a gap must be about 0.47–0.52 m (depending on
  // how cells line up) before it opens. Never the other way round: no path through a gap
  // narrower than the robot.
  for (const double gap : {0.38, 0.42, 0.46, 0.55, 0.60}) {
    const World w = gap_world(gap, {1, 1}, {5, 5});
    const PlanResult p = plan_start_to_goal(w);
    EXPECT_EQ(p.feasible, gap > 0.52) << "gap " << gap << ": " << p.message;
    if (p.feasible) expect_every_segment_free(w, p);
  }
}

TEST(Planner, StartInsideAnObstacleIsReported) {
  World w = test::empty_world(6, 6, {3, 3}, {5, 5});
  w.obstacles.push_back(make_pillar(4, {3.1, 3}, 0.2, 2.0, 0));
  const PlanResult p = plan_start_to_goal(w);
  EXPECT_FALSE(p.feasible);
  EXPECT_NE(p.message.find("start (3,3)"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("obstacle 4"), std::string::npos) << p.message;
}

TEST(Planner, OccupancyGridInflatesByTheFootprintPlusHalfADiagonal) {
  World w = test::empty_world(4, 4, {0.5, 0.5}, {3.5, 3.5});
  w.obstacles.push_back(make_pillar(1, {2, 2}, 0.25, 2.0, 0));
  const auto fps = robot_level_footprints(w, 0.0, {}, Movers::kInclude);
  const OccupancyGrid g(fps, 4, 4, 0.05, 0.20);
  EXPECT_EQ(g.nx(), 80);
  const double blocked_radius = 0.25 + 0.20 + g.margin_m();
  for (int iy = 0; iy < g.ny(); ++iy) {
    for (int ix = 0; ix < g.nx(); ++ix) {
      const Cell c{ix, iy};
      const Eigen::Vector2d p = g.centre_m(c);
      const double wall = std::min({p.x(), 4 - p.x(), p.y(), 4 - p.y()});
      const bool expect =
          (p - Eigen::Vector2d(2, 2)).norm() < blocked_radius || wall - 0.2 < g.margin_m();
      ASSERT_EQ(g.blocked(c), expect) << ix << "," << iy;
    }
  }
}

TEST(Planner, PaperArenaPathsAreFeasibleAndTimed) {
  for (const World& w : {paper6x6(), paper7x10()}) {
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult p = plan_start_to_goal(w);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(p.feasible) << w.name << ": " << p.message;
    const double straight = (w.goal_m - Eigen::Vector2d(w.start.x_m, w.start.y_m)).norm();
    std::printf("%s: shortest %.3f m (straight %.3f m, grid %.3f m), %zu cells expanded, %.1f ms\n",
                w.name.c_str(), p.length_m, straight, p.grid_length_m, p.expanded_cells, ms);
    EXPECT_GT(p.length_m, straight);  // the obstacles are in the way
    EXPECT_LT(p.length_m, 1.3 * straight);
    expect_every_segment_free(w, p);
  }
}

TEST(Planner, RandomWorldPathsAreCollisionFree) {
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const LoadResult r = make_world("random:" + std::to_string(seed) + ",size=8x8,obstacles=14");
    ASSERT_TRUE(r.ok()) << r.error;
    const PlanResult p = plan_start_to_goal(*r.world);
    ASSERT_TRUE(p.feasible);
    expect_every_segment_free(*r.world, p);
  }
}

}  // namespace
}  // namespace parallax::sim
