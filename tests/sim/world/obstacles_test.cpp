// Obstacle builders: a person is two legs, a torso, two arms and a head; styles vary by
// seed; only the legs reach below the robot's top.
#include <gtest/gtest.h>

#include <set>

#include "sim_hal/world/footprint.hpp"
#include "sim_hal/world/obstacles.hpp"

namespace parallax::sim {
namespace {

TEST(Obstacles, PersonHasTheSixPartsStandingOnTheFloor) {
  const Obstacle p = make_person(3, {2.0, 1.0}, 0.5, 42);
  EXPECT_EQ(p.id, 3);
  EXPECT_EQ(p.kind, ObstacleKind::kPerson);
  EXPECT_EQ(p.position_m, Eigen::Vector2d(2.0, 1.0));
  EXPECT_DOUBLE_EQ(p.yaw_rad, 0.5);
  std::set<std::string> names;
  double top = 0.0;
  for (const Part& part : p.parts) {
    names.insert(part.name);
    EXPECT_GE(part.z_min_m, 0.0);
    EXPECT_GT(part.z_max_m, part.z_min_m);
    top = std::max(top, part.z_max_m);
  }
  EXPECT_EQ(names, (std::set<std::string>{"leg_l", "leg_r", "torso", "arm_l", "arm_r", "head"}));
  EXPECT_GE(top, 1.55);
  EXPECT_LE(top, 1.90);
}

TEST(Obstacles, OnlyTheLegsCanTouchTheRobot) {
  const Obstacle p = make_person(1, {0, 0}, 0.0, 7);
  for (const Part& part : p.parts) {
    const bool leg = part.name.rfind("leg", 0) == 0;
    EXPECT_EQ(can_touch_robot(part, 0.30), leg) << part.name;
  }
}

TEST(Obstacles, PersonStyleVariesBySeedAndRepeatsForTheSameSeed) {
  const Obstacle a = make_person(1, {0, 0}, 0.0, 1);
  const Obstacle a2 = make_person(1, {0, 0}, 0.0, 1);
  std::set<std::tuple<int, int, int>> shirts;
  std::set<double> heights;
  for (std::uint64_t s = 0; s < 40; ++s) {
    const Obstacle p = make_person(1, {0, 0}, 0.0, s);
    const Part& torso = p.parts[2];
    ASSERT_EQ(torso.name, "torso");
    shirts.insert({torso.colour.r, torso.colour.g, torso.colour.b});
    heights.insert(p.parts.back().z_max_m);
  }
  EXPECT_GT(shirts.size(), 20u);
  EXPECT_EQ(heights.size(), 40u);
  for (std::size_t i = 0; i < a.parts.size(); ++i) {
    EXPECT_EQ(a.parts[i].radius_m, a2.parts[i].radius_m);
    EXPECT_EQ(a.parts[i].colour.r, a2.parts[i].colour.r);
  }
}

TEST(Obstacles, BoxAndPillarAreOnePartEach) {
  const Obstacle b = make_box(2, {1, 1}, 0.3, {0.3, 0.2}, 0.8, 5);
  ASSERT_EQ(b.parts.size(), 1u);
  EXPECT_EQ(b.kind, ObstacleKind::kBox);
  EXPECT_EQ(b.parts[0].shape, Part::Shape::kBox);
  EXPECT_EQ(b.parts[0].half_extent_m, Eigen::Vector2d(0.3, 0.2));
  EXPECT_DOUBLE_EQ(b.parts[0].z_max_m, 0.8);
  const Obstacle c = make_pillar(4, {2, 2}, 0.15, 2.5, 5);
  ASSERT_EQ(c.parts.size(), 1u);
  EXPECT_EQ(c.kind, ObstacleKind::kPillar);
  EXPECT_EQ(c.parts[0].shape, Part::Shape::kCylinder);
  EXPECT_DOUBLE_EQ(c.parts[0].radius_m, 0.15);
}

TEST(Obstacles, BoundingRadiusHoldsEveryPart) {
  const Obstacle p = make_person(1, {0, 0}, 0.0, 9);
  const double r = bounding_radius_m(p);
  EXPECT_GT(r, 0.2);
  EXPECT_LT(r, 0.35);
  EXPECT_NEAR(bounding_radius_m(make_box(1, {0, 0}, 0, {0.3, 0.4}, 1, 0)), 0.5, 1e-12);
}

TEST(Obstacles, NextIdIsOneAboveTheLargest) {
  World w;
  EXPECT_EQ(next_obstacle_id(w), 1);
  w.obstacles.push_back(make_pillar(7, {1, 1}, 0.1, 1, 0));
  w.obstacles.push_back(make_pillar(3, {2, 1}, 0.1, 1, 0));
  EXPECT_EQ(next_obstacle_id(w), 8);
}

}  // namespace
}  // namespace parallax::sim
