// The simulated robot is built from the robot description: its collision disc, plant and
// camera rig follow the description, so another robot is one changed description.
#include "sim_hal/runner/sim_robot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/world/make_world.hpp"

namespace parallax::sim {
namespace {

config::RobotParams robot_with_footprint(double radius_m) {
  config::RobotParams r = config::kDefaultRobot;
  r.chassis.footprint_radius_m = radius_m;
  return r;
}

// An empty 4 m × 4 m arena; the robot starts 1 m from the west wall, facing it, and drives
// at it until it touches (or 10 s pass).
Contact drive_into_west_wall(SimRobot& robot) {
  World w;
  w.size_x_m = 4.0;
  w.size_y_m = 4.0;
  robot.plant().set_pose({1.0, 2.0, std::numbers::pi});
  robot.plant().set_motor_voltage_v(6.0, 6.0);
  for (int i = 0; i < 10000; ++i) {
    const Contact c = robot.advance(w, i * 1e-3, 1e-3);
    if (c.hit) return c;
  }
  return {};
}

TEST(SimRobot, TheCollisionRadiusIsTheFootprintOfTheRobotDescription) {
  SimRobot small(robot_with_footprint(0.20));
  SimRobot wide(robot_with_footprint(0.30));
  EXPECT_DOUBLE_EQ(small.disc().radius_m, 0.20);
  EXPECT_DOUBLE_EQ(wide.disc().radius_m, 0.30);
  const Contact s = drive_into_west_wall(small);
  const Contact w = drive_into_west_wall(wide);
  ASSERT_TRUE(s.hit);
  ASSERT_TRUE(w.hit);
  // Each stops with its centre one footprint radius from the wall, the wider one sooner.
  EXPECT_NEAR(s.robot_centre_m.x(), 0.20, 1e-6);
  EXPECT_NEAR(w.robot_centre_m.x(), 0.30, 1e-6);
  EXPECT_LT(w.t_s, s.t_s);
  EXPECT_TRUE(small.collided());
  EXPECT_NEAR(small.plant().pose().x_m, 0.20, 1e-6);
}

TEST(SimRobot, ClearanceIsMeasuredFromTheDescribedFootprint) {
  World w;
  w.size_x_m = 4.0;
  w.size_y_m = 4.0;
  SimRobot small(robot_with_footprint(0.20));
  SimRobot wide(robot_with_footprint(0.30));
  small.plant().set_pose({1.0, 2.0, 0.0});
  wide.plant().set_pose({1.0, 2.0, 0.0});
  EXPECT_NEAR(small.clearance(w, 0.0).distance_m, 0.80, 1e-9);
  EXPECT_NEAR(wide.clearance(w, 0.0).distance_m, 0.70, 1e-9);
}

TEST(SimRobot, ThePlantAndTheCameraRigAreTheDescribedOnes) {
  config::RobotParams r = config::kDefaultRobot;
  r.chassis.track_width_m = 0.42;
  r.camera.baseline_m = 0.20;
  r.camera.mount_height_m = 0.40;
  r.camera.width_px = 640;
  const SimRobot robot(r);
  EXPECT_EQ(robot.plant().params().chassis.track_width_m, 0.42);
  const StereoRig rig = robot.rig();
  EXPECT_EQ(rig.baseline_m, 0.20);
  EXPECT_EQ(rig.mount_height_m, 0.40);
  EXPECT_EQ(rig.width_px, 640);
}

// A world is checked for the robot that will drive it: the paper arena's start is 0.5 m
// from the walls, where a robot of 0.8 m radius cannot stand.
TEST(SimRobot, AWorldIsCheckedForTheDescribedRobot) {
  const RobotDisc wide = robot_disc(robot_with_footprint(0.80));
  EXPECT_TRUE(make_world("paper6x6").ok());
  EXPECT_TRUE(make_world("paper6x6", robot_disc(config::kDefaultRobot)).ok());
  const LoadResult paper = make_world("paper6x6", wide);
  EXPECT_FALSE(paper.ok());
  EXPECT_NE(paper.error.find("0.80 m footprint"), std::string::npos) << paper.error;
  EXPECT_TRUE(make_world("random:7").ok());
  EXPECT_FALSE(make_world("random:7", wide).ok());
}

}  // namespace
}  // namespace parallax::sim
