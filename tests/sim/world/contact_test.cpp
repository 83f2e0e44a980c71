// First contact of a moving robot circle, against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/contact.hpp"
#include "tests/sim/world/test_worlds.hpp"

namespace parallax::sim {
namespace {

constexpr double kR = 0.20;  // robot footprint radius

World pillar_world(Eigen::Vector2d c, double r) {
  World w = test::empty_world(8, 6, {0.5, 0.5}, {7.5, 5.5});
  w.obstacles.push_back(make_pillar(5, c, r, 2.0, 0));
  return w;
}

TEST(Contact, HeadOnIntoAPillarHitsWhenCentresAreBothRadiiApart) {
  const World w = pillar_world({4, 3}, 0.15);
  // From x = 1 to x = 7 over 2..4 s: 3 m/s; contact at x = 4 - 0.35 = 3.65.
  const Contact c = first_contact(w, {1, 3}, {7, 3}, 2.0, 4.0);
  ASSERT_TRUE(c.hit);
  EXPECT_EQ(c.obstacle_id, 5);
  EXPECT_NEAR(c.t_s, 2.0 + (3.65 - 1.0) / 3.0, 1e-12);
  EXPECT_TRUE(c.robot_centre_m.isApprox(Eigen::Vector2d(3.65, 3)));
  EXPECT_TRUE(c.point_m.isApprox(Eigen::Vector2d(3.85, 3)));
}

TEST(Contact, OffsetApproachHitsOnTheChord) {
  const World w = pillar_world({4, 3.2}, 0.15);
  // |(x - 4, -0.2)| = 0.35  ->  x = 4 - sqrt(0.35² - 0.2²).
  const double x = 4.0 - std::sqrt(0.35 * 0.35 - 0.04);
  const Contact c = first_contact(w, {1, 3}, {7, 3}, 0.0, 6.0);
  ASSERT_TRUE(c.hit);
  EXPECT_NEAR(c.t_s, x - 1.0, 1e-12);
  // The contact point lies on the pillar, on the line between the centres.
  EXPECT_NEAR((c.point_m - Eigen::Vector2d(4, 3.2)).norm(), 0.15, 1e-12);
  EXPECT_NEAR(clearance_at(w, c.robot_centre_m).distance_m, 0.0, 1e-12);
}

TEST(Contact, PassingByWithClearanceDoesNotHit) {
  const World w = pillar_world({4, 3.36}, 0.15);  // 0.01 m more than both radii
  EXPECT_FALSE(first_contact(w, {1, 3}, {7, 3}, 0.0, 1.0).hit);
}

TEST(Contact, StoppingShortOfThePillarDoesNotHit) {
  const World w = pillar_world({4, 3}, 0.15);
  EXPECT_FALSE(first_contact(w, {1, 3}, {3.64, 3}, 0.0, 1.0).hit);
  EXPECT_TRUE(first_contact(w, {1, 3}, {3.66, 3}, 0.0, 1.0).hit);
}

TEST(Contact, BoxFaceAndRotatedBoxCorner) {
  World w = test::empty_world(8, 6, {0.5, 0.5}, {7.5, 5.5});
  w.obstacles.push_back(make_box(1, {4, 3}, 0.0, {0.3, 0.5}, 1.0, 0));
  Contact c = first_contact(w, {1, 3.2}, {7, 3.2}, 0.0, 6.0);
  ASSERT_TRUE(c.hit);
  EXPECT_NEAR(c.t_s, (4 - 0.3 - kR) - 1.0, 1e-12);  // face at x = 3.7
  EXPECT_TRUE(c.point_m.isApprox(Eigen::Vector2d(3.7, 3.2)));
  // Rotated 45°: the corner points at the robot, sqrt(2) * 0.3 from the centre.
  w.obstacles[0] = make_box(1, {4, 3}, M_PI / 4, {0.3, 0.3}, 1.0, 0);
  c = first_contact(w, {1, 3}, {7, 3}, 0.0, 6.0);
  ASSERT_TRUE(c.hit);
  EXPECT_NEAR(c.t_s, (4 - 0.3 * std::sqrt(2.0) - kR) - 1.0, 1e-12);
}

TEST(Contact, GrazingTheBoxCornerFollowsTheCornerCircle) {
  World w = test::empty_world(8, 6, {0.5, 0.5}, {7.5, 5.5});
  w.obstacles.push_back(make_box(1, {4, 3}, 0.0, {0.3, 0.3}, 1.0, 0));
  // Moving along y = 3.45: 0.15 above the top face, so the robot meets the corner (3.7, 3.3)
  // at |(x - 3.7, 0.15)| = 0.2  ->  x = 3.7 - sqrt(0.04 - 0.0225).
  const Contact c = first_contact(w, {1, 3.45}, {7, 3.45}, 0.0, 6.0);
  ASSERT_TRUE(c.hit);
  EXPECT_NEAR(c.robot_centre_m.x(), 3.7 - std::sqrt(0.04 - 0.0225), 1e-12);
  EXPECT_TRUE(c.point_m.isApprox(Eigen::Vector2d(3.7, 3.3), 1e-12));
}

TEST(Contact, WallIsHitAtRadiusFromTheBorder) {
  const World w = test::empty_world(8, 6, {0.5, 0.5}, {7.5, 5.5});
  const Contact c = first_contact(w, {6, 3}, {9, 3}, 0.0, 3.0);
  ASSERT_TRUE(c.hit);
  EXPECT_EQ(c.obstacle_id, 0);
  EXPECT_NEAR(c.t_s, 8.0 - kR - 6.0, 1e-12);
  EXPECT_TRUE(c.point_m.isApprox(Eigen::Vector2d(8, 3)));
}

TEST(Contact, AlreadyTouchingReportsTheStartTime) {
  const World w = pillar_world({4, 3}, 0.15);
  const Contact c = first_contact(w, {3.7, 3}, {1, 3}, 5.0, 6.0);  // overlapping, moving away
  ASSERT_TRUE(c.hit);
  EXPECT_DOUBLE_EQ(c.t_s, 5.0);
}

TEST(Contact, EarliestOfSeveralObstacles) {
  World w = pillar_world({5, 3}, 0.15);
  w.obstacles.push_back(make_box(9, {3, 3}, 0.0, {0.2, 0.2}, 1.0, 0));
  const Contact c = first_contact(w, {1, 3}, {7, 3}, 0.0, 6.0);
  ASSERT_TRUE(c.hit);
  EXPECT_EQ(c.obstacle_id, 9);
  EXPECT_NEAR(c.t_s, 3 - 0.2 - kR - 1.0, 1e-12);
}

TEST(Contact, PartsAboveTheRobotAreIgnored) {
  World w = test::empty_world(8, 6, {0.5, 0.5}, {7.5, 5.5});
  Obstacle table = make_box(1, {4, 3}, 0.0, {0.5, 0.5}, 0.8, 0);
  table.parts[0].z_min_m = 0.35;
  w.obstacles.push_back(table);
  EXPECT_FALSE(first_contact(w, {1, 3}, {7, 3}, 0.0, 6.0).hit);
}

TEST(Contact, SweepPrimitivesMatchClosedForms) {
  // Point from (-2, 0) along +x (b = (4, 0)) into a unit circle at the origin: τ = 0.25.
  auto t = sweep_point_circle({-2, 0}, {4, 0}, {0, 0}, 1.0);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 0.25, 1e-15);
  EXPECT_FALSE(sweep_point_circle({-2, 1.01}, {4, 0}, {0, 0}, 1.0));
  EXPECT_FALSE(sweep_point_circle({2, 0}, {4, 0}, {0, 0}, 1.0));  // moving away
  // Rounded box |x| <= 1, |y| <= 0.5 grown by 0.25, approached along the diagonal.
  t = sweep_point_rounded_box({-3, -3}, {3, 3}, {1, 0.5}, 0.25);
  ASSERT_TRUE(t);
  // The point (s, s), s = -3 + 3τ, passes 0.354 m from the corner circle at (-1, -0.5)
  // (radius 0.25, a miss) and enters through the grown bottom face y = -0.75 at s = -0.75,
  // where |x| = 0.75 <= 1: τ = 0.75.
  EXPECT_NEAR(*t, 0.75, 1e-12);
}

}  // namespace
}  // namespace parallax::sim
