// Walking persons: they follow their waypoints at their speed, and collision code sees
// them where obstacle_pose_at says.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/obstacle_motion.hpp"
#include "tests/sim/world/test_worlds.hpp"

namespace parallax::sim {
namespace {

Obstacle walker() {
  // An L-shaped walk: 2 m east, then 1 m north, at 0.5 m/s.
  return make_walking_person(1, {{1, 1}, {3, 1}, {3, 2}}, 0.5, 3);
}

TEST(MovingPerson, FollowsItsWaypointsAtItsSpeed) {
  const Obstacle o = walker();
  ASSERT_TRUE(o.moving());
  EXPECT_DOUBLE_EQ(walk_length_m(o), 3.0);
  for (double t = 0.0; t <= 12.0; t += 0.25) {
    const Pose2d p = obstacle_pose_at(o, t);
    // Ping-pong: arc length along the L from its start, period 12 s (2 x 3 m / 0.5 m/s).
    double s = std::fmod(0.5 * t, 6.0);
    if (s > 3.0) s = 6.0 - s;
    const Eigen::Vector2d expected =
        s <= 2.0 ? Eigen::Vector2d(1 + s, 1) : Eigen::Vector2d(3, 1 + (s - 2));
    EXPECT_NEAR(p.x_m, expected.x(), 1e-12) << "t = " << t;
    EXPECT_NEAR(p.y_m, expected.y(), 1e-12) << "t = " << t;
  }
  EXPECT_NEAR(obstacle_pose_at(o, 1.0).yaw_rad, 0.0, 1e-12);              // east
  EXPECT_NEAR(obstacle_pose_at(o, 5.0).yaw_rad, M_PI / 2, 1e-12);         // north
  EXPECT_NEAR(obstacle_pose_at(o, 7.0).yaw_rad, -M_PI / 2, 1e-12);        // back south
  EXPECT_NEAR(std::abs(obstacle_pose_at(o, 11.0).yaw_rad), M_PI, 1e-12);  // back west
}

TEST(MovingPerson, SpeedBetweenSamplesIsTheWalkingSpeed) {
  const Obstacle o = walker();
  const double dt = 0.01;
  for (double t = 0.1; t < 11.9; t += 0.37) {
    const Pose2d a = obstacle_pose_at(o, t);
    const Pose2d b = obstacle_pose_at(o, t + dt);
    const double v = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / dt;
    // At a corner the chord is shorter than the arc; elsewhere the speed is exact.
    EXPECT_LE(v, 0.5 + 1e-9);
    EXPECT_GE(v, 0.5 * std::sqrt(0.5) - 1e-9);
  }
}

TEST(MovingPerson, BreakpointsAreTheWaypointArrivals) {
  const Obstacle o = walker();
  const auto t = walk_breakpoints_s(o, -1.0, 25.0);
  // Out: 0 (start), 4 (corner), 6 (end, turns), back: 8 (corner), 12 (start, turns), ...
  const std::vector<double> expected{0, 4, 6, 8, 12, 16, 18, 20, 24};
  ASSERT_EQ(t.size(), expected.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    EXPECT_NEAR(t[i], expected[i], 1e-12);
  EXPECT_TRUE(walk_breakpoints_s(make_person(2, {1, 1}, 0, 0), 0, 10).empty());
}

TEST(MovingPerson, WalksIntoAStandingRobotAtTheAnalyticTime) {
  World w = test::empty_world(8, 6, {0.5, 0.5}, {7.5, 5.5});
  // Walks east along y = 3 from x = 1 at 0.8 m/s; robot waits at (5, 3 + hip): directly in
  // front of the left leg, so first contact when leg and robot circles touch.
  w.obstacles.push_back(make_walking_person(1, {{1, 3}, {7, 3}}, 0.8, 4));
  const Part& leg = w.obstacles[0].parts[0];
  const Eigen::Vector2d robot(5.0, 3.0 + leg.centre_m.y());
  const Contact c = first_contact(w, robot, robot, 0.0, 10.0);
  ASSERT_TRUE(c.hit);
  EXPECT_EQ(c.obstacle_id, 1);
  const double contact_x = 5.0 - leg.radius_m - 0.20;  // leg centre x at contact
  EXPECT_NEAR(c.t_s, (contact_x - 1.0) / 0.8, 1e-9);
}

TEST(MovingPerson, WalkerTurningBackBeforeTheRobotNeverHitsIt) {
  World w = test::empty_world(8, 6, {0.5, 0.5}, {7.5, 5.5});
  w.obstacles.push_back(make_walking_person(1, {{1, 3}, {4, 3}}, 1.0, 4));
  // The walk's nearest approach leaves 0.1 m: person bound at x = 4 + leg r, robot at 4.6.
  const Part& leg = w.obstacles[0].parts[0];
  const Eigen::Vector2d robot(4.0 + leg.radius_m + 0.30, 3.0 + leg.centre_m.y());
  EXPECT_FALSE(first_contact(w, robot, robot, 0.0, 30.0).hit);
  EXPECT_FALSE(first_contact(w, robot, robot, 0.0, 30.0, {}, Movers::kExclude).hit);
}

TEST(MovingPerson, RobotAndWalkerMovingTowardsEachOther) {
  World w = test::empty_world(10, 6, {0.5, 0.5}, {9.5, 5.5});
  // Walker east from x = 1 at 1 m/s along y = 3 + hip offset cancelled so its left leg is on
  // y = 3; robot west from x = 9 at 0.5 m/s along y = 3. Closing speed 1.5 m/s.
  Obstacle o = make_walking_person(1, {{1, 3}, {9, 3}}, 1.0, 8);
  const double hip = o.parts[0].centre_m.y();
  for (auto& p : o.waypoints_m)
    p.y() -= hip;
  o.position_m = o.waypoints_m[0];
  w.obstacles.push_back(o);
  const double gap = 8.0 - o.parts[0].radius_m - 0.20;  // leg centre to robot centre at contact
  const Contact c = first_contact(w, {9, 3}, {5, 3}, 0.0, 8.0);
  ASSERT_TRUE(c.hit);
  EXPECT_NEAR(c.t_s, gap / 1.5, 1e-9);
}

}  // namespace
}  // namespace parallax::sim
