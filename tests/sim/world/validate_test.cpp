// validate_world: refuses infeasible and broken worlds with a clear message.
#include <gtest/gtest.h>

#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/validate.hpp"
#include "sim_hal/world/world_json.hpp"
#include "tests/sim/world/test_worlds.hpp"

namespace parallax::sim {
namespace {

TEST(Validate, WallOfBoxesIsRefused) {
  const World w = test::wall_of_boxes(3.0);
  const Validation v = validate_world(w);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.error,
            "no collision-free path from start (0.5,0.5) to goal (5.5,5.5) for a 0.20 m footprint");
}

TEST(Validate, WallOfBoxesFromAFileIsRefusedByMakeWorld) {
  const std::string path = testing::TempDir() + "/parallax_wall_of_boxes.json";
  ASSERT_EQ(save_world_file(test::wall_of_boxes(3.0), path), "");
  ASSERT_TRUE(load_world_file(path).ok());  // a well-formed file ...
  const LoadResult r = make_world(path);    // ... but not a usable world
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error, path +
                         ": no collision-free path from start (0.5,0.5) to goal (5.5,5.5) for "
                         "a 0.20 m footprint");
}

TEST(Validate, RemovingOneBoxOpensTheWall) {
  World w = test::wall_of_boxes(3.0);
  w.obstacles.erase(w.obstacles.begin() + 2);
  const Validation v = validate_world(w);
  EXPECT_TRUE(v.ok) << v.error;
  EXPECT_TRUE(v.plan.feasible);
}

TEST(Validate, StartOrGoalInCollision) {
  World w = test::empty_world(6, 6, {0.5, 0.5}, {5.5, 5.5});
  w.obstacles.push_back(make_pillar(3, {0.8, 0.6}, 0.15, 2.0, 0));
  EXPECT_EQ(validate_world(w).error,
            "start (0.5,0.5): the 0.20 m footprint touches or overlaps obstacle 3 (by 0.034 m)");
  w.obstacles.clear();
  w.goal_m = {5.9, 5.5};
  EXPECT_EQ(validate_world(w).error,
            "goal (5.9,5.5): the 0.20 m footprint touches or crosses a wall (by 0.1 m)");
}

TEST(Validate, StartOrGoalOutsideTheArena) {
  World w = test::empty_world(6, 6, {-1, 0.5}, {5.5, 5.5});
  EXPECT_EQ(validate_world(w).error, "start: (-1,0.5) is outside the arena [0, 6] x [0, 6] m");
  w.start = {0.5, 0.5, 0.0};
  w.goal_m = {6.5, 5.5};
  EXPECT_EQ(validate_world(w).error, "goal_m: (6.5,5.5) is outside the arena [0, 6] x [0, 6] m");
}

TEST(Validate, WalkerCrossingTheGoalIsRefused) {
  World w = test::empty_world(6, 6, {0.5, 0.5}, {5.0, 5.0});
  w.obstacles.push_back(make_walking_person(1, {{3, 5}, {5.6, 5}}, 0.5, 0));
  const Validation v = validate_world(w);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.error.rfind("goal (5,5): on the walking path of obstacle 1", 0), 0u) << v.error;
}

TEST(Validate, BrokenFieldsAreReportedBeforePlanning) {
  World w = test::empty_world(6, 6, {0.5, 0.5}, {5.5, 5.5});
  w.obstacles.push_back(make_pillar(1, {3, 3}, 0.15, 2.0, 0));
  w.obstacles.push_back(make_pillar(1, {4, 3}, 0.15, 2.0, 0));
  EXPECT_EQ(validate_world(w).error, "obstacles[1].id: 1 is already used by obstacles[0]");
}

}  // namespace
}  // namespace parallax::sim
