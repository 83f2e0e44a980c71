// Footprints and clearance against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/footprint.hpp"
#include "tests/sim/world/test_worlds.hpp"

namespace parallax::sim {
namespace {

Footprint circle(Eigen::Vector2d c, double r) {
  Footprint f;
  f.shape = Part::Shape::kCylinder;
  f.centre_m = c;
  f.radius_m = r;
  return f;
}

Footprint rect(Eigen::Vector2d c, Eigen::Vector2d h, double yaw) {
  Footprint f;
  f.shape = Part::Shape::kBox;
  f.centre_m = c;
  f.half_extent_m = h;
  f.yaw_rad = yaw;
  return f;
}

TEST(Footprint, SignedDistanceToCircle) {
  const Footprint f = circle({1, 1}, 0.5);
  EXPECT_NEAR(signed_distance_m(f, {3, 1}), 1.5, 1e-12);
  EXPECT_NEAR(signed_distance_m(f, {1, 1.2}), -0.3, 1e-12);
  EXPECT_TRUE(closest_point_m(f, {3, 1}).isApprox(Eigen::Vector2d(1.5, 1)));
}

TEST(Footprint, SignedDistanceToRotatedRectangle) {
  // A 45° square with half side 0.5: its corner points along +x at sqrt(2)/2.
  const Footprint f = rect({0, 0}, {0.5, 0.5}, M_PI / 4);
  EXPECT_NEAR(signed_distance_m(f, {2, 0}), 2.0 - std::sqrt(0.5), 1e-12);
  // Face distance: along the diagonal direction (1,1)/sqrt2 the face is 0.5 away.
  EXPECT_NEAR(signed_distance_m(f, {1, 1}), std::sqrt(2.0) - 0.5, 1e-12);
  EXPECT_NEAR(signed_distance_m(f, {0, 0}), -0.5, 1e-12);
  EXPECT_TRUE(closest_point_m(f, {2, 0}).isApprox(Eigen::Vector2d(std::sqrt(0.5), 0), 1e-12));
  const auto [lo, hi] = bounds_m(f);
  EXPECT_NEAR(hi.x(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(lo.y(), -std::sqrt(0.5), 1e-12);
}

TEST(Clearance, ToAPillarIsCentreDistanceMinusBothRadii) {
  World w = test::empty_world(6, 6, {0.5, 0.5}, {5.5, 5.5});
  w.obstacles.push_back(make_pillar(1, {3, 3}, 0.15, 2.0, 0));
  const Clearance c = clearance_at(w, {3, 2}, 0.0);
  EXPECT_NEAR(c.distance_m, 1.0 - 0.15 - 0.20, 1e-12);
  EXPECT_EQ(c.obstacle_id, 1);
  EXPECT_TRUE(c.nearest_m.isApprox(Eigen::Vector2d(3, 2.85)));
  // Overlap reads as negative clearance (penetration depth).
  EXPECT_NEAR(clearance_at(w, {3, 2.7}).distance_m, 0.3 - 0.35, 1e-12);
}

TEST(Clearance, ToTheWallIsDistanceToTheBorderMinusRadius) {
  const World w = test::empty_world(6, 4, {0.5, 0.5}, {5.5, 3.5});
  const Clearance c = clearance_at(w, {5.5, 2.0});
  EXPECT_NEAR(c.distance_m, 0.3, 1e-12);
  EXPECT_EQ(c.obstacle_id, 0);
  EXPECT_TRUE(c.nearest_m.isApprox(Eigen::Vector2d(6, 2)));
  EXPECT_NEAR(clearance_at(w, {1.0, 0.1}).distance_m, -0.1, 1e-12);
}

TEST(Clearance, PartsAboveTheRobotDoNotCount) {
  World w = test::empty_world(6, 6, {0.5, 0.5}, {5.5, 5.5});
  Obstacle shelf = make_box(1, {3, 3}, 0.0, {0.5, 0.5}, 1.0, 0);
  shelf.parts[0].z_min_m = 0.30;  // exactly at the robot's top: passes over it
  w.obstacles.push_back(shelf);
  EXPECT_NEAR(clearance_at(w, {3, 3}).distance_m, 3.0 - 0.2, 1e-12);  // only walls
  w.obstacles[0].parts[0].z_min_m = 0.29;
  EXPECT_LT(clearance_at(w, {3, 3}).distance_m, 0.0);
}

TEST(Clearance, APersonIsTouchedAtTheLegs) {
  World w = test::empty_world(6, 6, {0.5, 0.5}, {5.5, 5.5});
  const Obstacle p = make_person(1, {3, 3}, 0.0, 11);  // faces +x; legs at y = 3 ± hip
  w.obstacles.push_back(p);
  const Part& leg_l = p.parts[0];
  const Eigen::Vector2d leg_centre = Eigen::Vector2d(3, 3) + leg_l.centre_m;
  const Eigen::Vector2d probe = leg_centre + Eigen::Vector2d(0, 1.0);
  EXPECT_NEAR(clearance_at(w, probe).distance_m, 1.0 - leg_l.radius_m - 0.2, 1e-12);
}

TEST(Footprint, RobotLevelFootprintsFollowObstaclePose) {
  World w = test::empty_world(6, 6, {0.5, 0.5}, {5.5, 5.5});
  w.obstacles.push_back(make_person(1, {3, 3}, M_PI / 2, 2));  // faces +y: legs along x
  const auto fps = robot_level_footprints(w, 0.0, {}, Movers::kInclude);
  ASSERT_EQ(fps.size(), 2u);
  const double hip = w.obstacles[0].parts[0].centre_m.y();
  EXPECT_NEAR(fps[0].centre_m.x(), 3 - hip, 1e-12);  // the left leg is at -x when facing +y
  EXPECT_NEAR(fps[0].centre_m.y(), 3, 1e-12);
}

}  // namespace
}  // namespace parallax::sim
