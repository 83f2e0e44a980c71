// Clutter courses: deterministic, feasible for the robot's footprint over 200 seeds,
// obstacles inside the arena and off the start and goal, every gap closed to the robot or
// at least the open minimum (so every passage the planner uses is), dead ends in nearly
// every course; the dead-end measure itself on hand-made worlds; bad specs refused.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/clutter_world.hpp"
#include "sim_hal/world/dead_ends.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/map_image.hpp"
#include "sim_hal/world/obstacles.hpp"
#include "sim_hal/world/validate.hpp"
#include "sim_hal/world/world_compare.hpp"
#include "sim_hal/world/world_json.hpp"
#include "tests/sim/world/test_worlds.hpp"

namespace parallax::sim {
namespace {

// FNV-1a of the world file: a fingerprint of everything the generator decides.
std::uint64_t fingerprint(const World& w) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char c : world_to_json(w))
    h = (h ^ c) * 0x100000001b3ull;
  return h;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

bool segments_cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const double d1 = cross(b - a, c - a);
  const double d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c);
  const double d4 = cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

// Every pair of obstacles whose centre-to-centre line the planned path crosses: the path
// goes through the gap between them.
std::vector<std::pair<const Obstacle*, const Obstacle*>> gaps_crossed(const World& w,
                                                                      const PlanResult& plan) {
  std::vector<std::pair<const Obstacle*, const Obstacle*>> out;
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    for (std::size_t j = i + 1; j < w.obstacles.size(); ++j) {
      const Obstacle& a = w.obstacles[i];
      const Obstacle& b = w.obstacles[j];
      if (obstacle_gap_m(a, b) > 1.5) continue;  // not neighbours
      for (std::size_t k = 1; k < plan.path_m.size(); ++k) {
        if (segments_cross(plan.path_m[k - 1], plan.path_m[k], a.position_m, b.position_m)) {
          out.emplace_back(&a, &b);
          break;
        }
      }
    }
  }
  return out;
}

TEST(ClutterWorld, TwoHundredSeedsAreFeasibleDeterministicAndKeepTheirRules) {
  const auto t0 = std::chrono::steady_clock::now();
  const GapRule rule = clutter_gap_rule();
  const double camera_range_m = 5.0;  // StateConfig::max_range_m: farther reads as free
  std::set<std::uint64_t> distinct;
  int pockets = 0, with_pocket = 0, crossed = 0;
  std::size_t obstacles = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const std::string spec = "clutter:" + std::to_string(seed);
    const LoadResult a = make_world(spec);
    ASSERT_TRUE(a.ok()) << spec << ": " << a.error;
    const LoadResult b = make_world(spec);
    ASSERT_TRUE(b.ok());
    ASSERT_EQ(first_difference(*a.world, *b.world), "") << spec;
    const World& w = *a.world;
    EXPECT_EQ(w.seed, seed);
    EXPECT_EQ(w.size_x_m, 10.0);
    EXPECT_EQ(w.size_y_m, 4.5);
    distinct.insert(fingerprint(w));
    obstacles += w.obstacles.size();
    // Feasible for the robot's footprint (make_world validated it; checked again here).
    const Validation v = validate_world(w);
    ASSERT_TRUE(v.ok) << spec << ": " << v.error;
    // The course is longer than the camera sees.
    const Eigen::Vector2d start(w.start.x_m, w.start.y_m);
    EXPECT_GT((w.goal_m - start).norm(), camera_range_m) << spec;
    // Inside the arena and off the start and the goal.
    for (const Obstacle& o : w.obstacles)
      EXPECT_GT(wall_gap_m(w, o), 0.0) << spec << " obstacle " << o.id;
    EXPECT_GE(clearance_at(w, start, 0.0).distance_m, 0.4 - 1e-9) << spec;
    EXPECT_GE(clearance_at(w, w.goal_m, 0.0).distance_m, 0.4 - 1e-9) << spec;
    // Every gap is closed to the robot or open by at least the minimum ...
    EXPECT_EQ(first_gap_violation(w, rule), "") << spec;
    // ... so every gap the planner's path goes through is at least the open minimum.
    for (const auto& [p, q] : gaps_crossed(w, v.plan)) {
      EXPECT_GE(obstacle_gap_m(*p, *q), rule.open_min_m) << spec << ": " << p->id << "-" << q->id;
      ++crossed;
    }
    const DeadEnds d = find_dead_ends(w);
    pockets += static_cast<int>(d.pockets.size());
    with_pocket += d.pockets.empty() ? 0 : 1;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "200 clutter courses generated twice and validated in %.2f s: %.1f obstacles, %.2f dead "
      "ends per course, %d with at least one, %d gaps crossed by the planned paths\n",
      s, static_cast<double>(obstacles) / 200.0, pockets / 200.0, with_pocket, crossed);
  EXPECT_EQ(distinct.size(), 200u);  // different seeds, different courses
  EXPECT_GE(pockets, 200);           // at least one dead end per course on average
  EXPECT_GE(with_pocket, 190);       // and in nearly every course
  EXPECT_GT(crossed, 200);           // the paths do thread gaps
}

TEST(ClutterWorld, SeedsGiveTheSameCoursesAsWhenThisTestWasWritten) {
  // Same spec, same course, across builds and machines (rng.hpp defines every draw). If the
  // generator is changed on purpose, old seeds name new courses: update these values and
  // say so, since recorded experiments refer to courses by spec.
  const LoadResult a = make_world("clutter:42");
  const LoadResult b = make_world("clutter:7,density=1.5,length=12,width=5");
  ASSERT_TRUE(a.ok() && b.ok()) << a.error << b.error;
  std::printf("fingerprints: %#llx %#llx\n", static_cast<unsigned long long>(fingerprint(*a.world)),
              static_cast<unsigned long long>(fingerprint(*b.world)));
  EXPECT_EQ(fingerprint(*a.world), 0x917b01761025520eull);
  EXPECT_EQ(fingerprint(*b.world), 0xbe6a2ba46b3304e4ull);
}

TEST(ClutterWorld, OptionsAreHonoured) {
  const LoadResult r = make_world("clutter:3,width=6,length=14,density=0.5");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.world->size_x_m, 14.0);
  EXPECT_EQ(r.world->size_y_m, 6.0);
  EXPECT_EQ(r.world->name, "clutter:3,density=0.5,length=14,width=6");
  EXPECT_LT(r.world->start.x_m, 1.0);
  EXPECT_GT(r.world->goal_m.x(), 13.0);
  // Density scales the clutter.
  std::size_t sparse = 0, dense = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const std::string s = std::to_string(seed);
    const LoadResult lo = make_world("clutter:" + s + ",density=0.5");
    const LoadResult hi = make_world("clutter:" + s + ",density=2");
    ASSERT_TRUE(lo.ok() && hi.ok()) << lo.error << hi.error;
    sparse += lo.world->obstacles.size();
    dense += hi.world->obstacles.size();
  }
  EXPECT_GT(dense, 2 * sparse);
}

TEST(ClutterWorld, ObstaclesArePostsAndSomeBoxes) {
  int posts = 0, boxes = 0, thin = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const LoadResult r = make_world("clutter:" + std::to_string(seed));
    ASSERT_TRUE(r.ok());
    for (const Obstacle& o : r.world->obstacles) {
      ASSERT_EQ(o.parts.size(), 1u);
      if (o.kind == ObstacleKind::kPillar) {
        ++posts;
        const double d = 2.0 * o.parts[0].radius_m;
        thin += d >= 0.11 && d <= 0.20;
      } else {
        EXPECT_EQ(o.kind, ObstacleKind::kBox);
        ++boxes;
      }
    }
  }
  EXPECT_EQ(thin, posts);  // 0.15 m posts, times 0.75..1.3
  EXPECT_GT(posts, 4 * boxes);
  EXPECT_GT(boxes, 0);
}

TEST(ClutterWorld, DeadEndMeasureFindsAHandMadePocketAndNothingInOpenGround) {
  World open = test::empty_world(8.0, 4.0, {0.5, 2.0}, {7.5, 2.0});
  const DeadEnds none = find_dead_ends(open);
  EXPECT_TRUE(none.pockets.empty());
  EXPECT_LT(none.max_retreat_m, 0.05);
  // A U of boxes open towards the start: 1.2 m deep inside, 0.8 m wide.
  World u = open;
  u.obstacles.push_back(make_box(1, {3.6, 1.5}, 0.0, {0.6, 0.05}, 0.8, 1));    // south side
  u.obstacles.push_back(make_box(2, {3.6, 2.5}, 0.0, {0.6, 0.05}, 0.8, 2));    // north side
  u.obstacles.push_back(make_box(3, {4.25, 2.0}, 0.0, {0.05, 0.55}, 0.8, 3));  // back
  const DeadEnds one = find_dead_ends(u);
  ASSERT_EQ(one.pockets.size(), 1u);
  // The robot centre gets to 4.2 - 0.2 = 4.0 m inside; out of the mouth at 3.0 m it can
  // turn round the side fences at about 3.0 - 0.2 = 2.8 m.
  EXPECT_NEAR(one.pockets[0].retreat_m, 1.2, 0.15);
  EXPECT_NEAR(one.pockets[0].deepest_m.x(), 4.0, 0.1);
  EXPECT_NEAR(one.pockets[0].deepest_m.y(), 2.0, 0.2);
  // The same U open towards the goal is no dead end for this mission.
  World back = open;
  for (Obstacle o : u.obstacles) {
    o.position_m.x() = 8.0 - o.position_m.x();
    back.obstacles.push_back(o);
  }
  EXPECT_TRUE(find_dead_ends(back).pockets.empty());
}

TEST(ClutterWorld, TheGapRuleAndFeasibilityFollowTheRobotsFootprint) {
  for (const double radius_m : {0.15, 0.30}) {
    RobotDisc robot;
    robot.radius_m = radius_m;
    const GapRule rule = clutter_gap_rule(robot);
    EXPECT_DOUBLE_EQ(rule.closed_max_m, 2 * radius_m - 0.15);
    EXPECT_DOUBLE_EQ(rule.open_min_m, 2 * radius_m + 0.10);
    PlannerOptions planner;
    planner.robot = robot;
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const std::string spec = "clutter:" + std::to_string(seed);
      const LoadResult r = make_world(spec, robot);
      ASSERT_TRUE(r.ok()) << spec << " r " << radius_m << ": " << r.error;
      EXPECT_EQ(first_gap_violation(*r.world, rule), "") << spec;
      EXPECT_TRUE(validate_world(*r.world, planner).ok) << spec;
    }
  }
}

TEST(ClutterWorld, SpecParsing) {
  const ClutterSpec ok = parse_clutter_spec("clutter:7,width=5.5,density=1.5,length=12");
  ASSERT_TRUE(ok.options) << ok.error;
  EXPECT_EQ(ok.options->seed, 7u);
  EXPECT_EQ(ok.options->density, 1.5);
  EXPECT_EQ(ok.options->length_m, 12.0);
  EXPECT_EQ(ok.options->width_m, 5.5);
  const auto defaults = parse_clutter_spec("clutter:1").options;
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults->density, 1.0);
  EXPECT_EQ(defaults->length_m, 10.0);
  EXPECT_EQ(defaults->width_m, 4.5);
  EXPECT_EQ(clutter_spec_string(*defaults), "clutter:1,density=1,length=10,width=4.5");
}

TEST(ClutterWorld, BadSpecsAreRefusedWithTheKeyNamed) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"clutter:", "clutter:: seed must be a non-negative integer, got \"\""},
      {"clutter:x", "clutter:x: seed must be a non-negative integer, got \"x\""},
      {"clutter:1,size=8x8",
       "clutter:1,size=8x8: unknown option \"size\" (expected density=D, length=L, width=W)"},
      {"clutter:1,density=lots", "clutter:1,density=lots: density must be a number, got \"lots\""},
      {"clutter:1,density=", "clutter:1,density=: density must be a number, got \"\""},
      {"clutter:1,density=3", "clutter:1,density=3: density must be 0.25..2, got 3"},
      {"clutter:1,length=2", "clutter:1,length=2: length must be 4..30, got 2"},
      {"clutter:1,width=12", "clutter:1,width=12: width must be 3..10, got 12"},
      {"clutter:1,width=nan", "clutter:1,width=nan: width must be a number, got \"nan\""},
      {"clutter:1,width=5,width=6", "clutter:1,width=5,width=6: width is given twice"},
  };
  for (const auto& [spec, error] : cases) {
    const LoadResult r = make_world(spec);
    EXPECT_FALSE(r.ok()) << spec;
    EXPECT_EQ(r.error, error);
  }
  ClutterOptions in_code;
  in_code.width_m = 2.0;
  EXPECT_EQ(make_clutter_world(in_code).error,
            "clutter:0,density=1,length=10,width=2: width must be 3..10, got 2");
}

TEST(ClutterWorld, ExtremeOptionsStillGiveFeasibleCourses) {
  for (const char* spec :
       {"clutter:5,density=2,width=3", "clutter:5,density=2,length=4",
        "clutter:5,density=0.25,length=30,width=10", "clutter:5,density=2,length=30,width=3"}) {
    const LoadResult r = make_world(spec);
    ASSERT_TRUE(r.ok()) << spec << ": " << r.error;
  }
}

TEST(ClutterWorld, WritesAMap) {
  std::filesystem::create_directories(PARALLAX_MAPS_DIR);
  const LoadResult r = make_world("clutter:1");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(write_map_png(*r.world, std::string(PARALLAX_MAPS_DIR) + "/clutter_1.png"), "");
}

}  // namespace
}  // namespace parallax::sim
