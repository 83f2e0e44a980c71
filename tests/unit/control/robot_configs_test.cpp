#include "firmware/control/robot_configs.hpp"

#include <gtest/gtest.h>

#include "firmware/config/robot_params.hpp"

namespace parallax::control {
namespace {

constexpr std::array<float, kActions> kPreferStraight{0, 1, 5, 1, 0};

// A wall across the camera's middle sectors, 0.6 m ahead of the robot centre.
SectorMemory wall_ahead() {
  SectorMemory m(with_robot(SectorMemoryConfig{}, config::kDefaultRobot));
  SectorDistances cam;
  cam.nearest_m.fill(5.0);
  cam.nearest_m[1] = cam.nearest_m[2] = cam.nearest_m[3] = 0.5;
  m.update(cam, {0, 0, 0}, 0.0);
  return m;
}

config::RobotParams robot_with_footprint(double radius_m) {
  config::RobotParams r = config::kDefaultRobot;
  r.chassis.footprint_radius_m = radius_m;
  return r;
}

TEST(RobotConfigs, TheShieldsContactReachFollowsTheFootprintInTheRobotDescription) {
  const SectorMemory m = wall_ahead();
  const ShieldConfig small = with_robot(ShieldConfig{}, robot_with_footprint(0.20));
  const ShieldConfig wide = with_robot(ShieldConfig{}, robot_with_footprint(0.55));
  EXPECT_DOUBLE_EQ(small.footprint_radius_m, 0.20);
  EXPECT_DOUBLE_EQ(wide.footprint_radius_m, 0.55);
  // Standing still: the default robot may drive at the wall (governed) without contact;
  // one of 0.55 m radius touches it within the horizon whatever it does, even at the floor
  // speed, so only the fallback is left.
  const ShieldResult s = shield_actions(m, {0, 0, 0}, 0.0, 0.0, {}, small, kPreferStraight);
  const ShieldResult w = shield_actions(m, {0, 0, 0}, 0.0, 0.0, {}, wide, kPreferStraight);
  EXPECT_TRUE(s.any_safe);
  EXPECT_TRUE(s.allowed[2]);
  EXPECT_GT(s.contact_step[2], small.rollout_steps);
  EXPECT_FALSE(w.any_safe);
  EXPECT_LE(w.contact_step[2], wide.rollout_steps);
}

TEST(RobotConfigs, AWiderFootprintSlowsTheGovernedSpeedTowardsAWall) {
  const SectorMemory m = wall_ahead();
  const ShieldConfig small = with_robot(ShieldConfig{}, robot_with_footprint(0.20));
  const ShieldConfig wider = with_robot(ShieldConfig{}, robot_with_footprint(0.30));
  const ShieldResult s = shield_actions(m, {0, 0, 0}, 0.0, 0.3, {}, small, kPreferStraight);
  const ShieldResult w = shield_actions(m, {0, 0, 0}, 0.0, 0.3, {}, wider, kPreferStraight);
  ASSERT_TRUE(s.allowed[2]);
  EXPECT_LT(w.speed_m_s[2], s.speed_m_s[2]);
}

TEST(RobotConfigs, TheShieldKeepsItsTuningAndTakesTheRobotsAcceleration) {
  config::RobotParams r = config::kDefaultRobot;
  r.limits.max_linear_accel_m_s2 = 0.4;
  const ShieldConfig c = with_robot(deployed_shield_config(), r);
  EXPECT_DOUBLE_EQ(c.accel_m_s2, 0.4);
  EXPECT_DOUBLE_EQ(c.margin_m, deployed_shield_config().margin_m);
  EXPECT_TRUE(c.avoid_unseen);
}

// The compile-time defaults are the default robot's, so the shipped behaviour is unchanged.
TEST(RobotConfigs, TheDefaultConfigsAreTheDefaultRobots) {
  const config::RobotParams& r = config::kDefaultRobot;
  const KinematicLimits k = kinematic_limits(r);
  const KinematicLimits kd;
  EXPECT_EQ(k.wheel_radius_m, kd.wheel_radius_m);
  EXPECT_EQ(k.track_width_m, kd.track_width_m);
  EXPECT_EQ(k.max_v_m_s, kd.max_v_m_s);
  EXPECT_EQ(k.max_omega_rad_s, kd.max_omega_rad_s);
  EXPECT_EQ(k.max_accel_m_s2, kd.max_accel_m_s2);
  EXPECT_EQ(k.max_alpha_rad_s2, kd.max_alpha_rad_s2);
  EXPECT_EQ(k.max_wheel_rad_s, kd.max_wheel_rad_s);
  const OdometryGeometry g = odometry_geometry(r);
  EXPECT_EQ(g.wheel_radius_m, OdometryGeometry{}.wheel_radius_m);
  EXPECT_EQ(g.track_width_m, OdometryGeometry{}.track_width_m);
  EXPECT_EQ(g.ticks_per_rev, OdometryGeometry{}.ticks_per_rev);
  const ShieldConfig s = with_robot(ShieldConfig{}, r);
  EXPECT_EQ(s.footprint_radius_m, ShieldConfig{}.footprint_radius_m);
  EXPECT_EQ(s.accel_m_s2, ShieldConfig{}.accel_m_s2);
  const SectorMemoryConfig mc = with_robot(SectorMemoryConfig{}, r);
  EXPECT_EQ(mc.image_width_px, SectorMemoryConfig{}.image_width_px);
  EXPECT_EQ(mc.hfov_rad, SectorMemoryConfig{}.hfov_rad);
  EXPECT_EQ(mc.mount_forward_m, SectorMemoryConfig{}.mount_forward_m);
  EXPECT_EQ(with_robot(StateConfig{}, r).image_width_px, StateConfig{}.image_width_px);
  EXPECT_EQ(with_robot(ActionConfig{}, r).v_base_m_s, ActionConfig{}.v_base_m_s);
}

TEST(RobotConfigs, KinematicsAndOdometryTakeTheRobotsWheels) {
  config::RobotParams r = config::kDefaultRobot;
  r.chassis.wheel_radius_m = 0.08;
  r.chassis.track_width_m = 0.42;
  r.chassis.encoder_ticks_per_rev = 1024;
  r.limits.max_linear_m_s = 0.8;
  const KinematicLimits k = kinematic_limits(r);
  EXPECT_EQ(k.wheel_radius_m, 0.08);
  EXPECT_EQ(k.track_width_m, 0.42);
  EXPECT_EQ(k.max_v_m_s, 0.8);
  const OdometryGeometry g = odometry_geometry(r);
  EXPECT_EQ(g.wheel_radius_m, 0.08);
  EXPECT_EQ(g.track_width_m, 0.42);
  EXPECT_EQ(g.ticks_per_rev, 1024);
  // 1 m/s forward = 1/0.08 rad/s on each wheel.
  const WheelSpeeds w = to_wheels({1.0, 0.0}, k.wheel_radius_m, k.track_width_m);
  EXPECT_DOUBLE_EQ(w.left_rad_s, 12.5);
  EXPECT_EQ(with_robot(ActionConfig{}, r).v_base_m_s, 0.8);
}

TEST(RobotConfigs, TheMemoryAndStateTakeTheRobotsCamera) {
  config::RobotParams r = config::kDefaultRobot;
  r.camera.width_px = 640;
  r.camera.hfov_rad = 1.5;
  r.camera.mount_forward_m = 0.0;
  const SectorMemoryConfig m = with_robot(SectorMemoryConfig{}, r);
  EXPECT_EQ(m.image_width_px, 640);
  EXPECT_EQ(m.hfov_rad, 1.5);
  EXPECT_EQ(m.mount_forward_m, 0.0);
  EXPECT_EQ(with_robot(StateConfig{}, r).image_width_px, 640);
}

}  // namespace
}  // namespace parallax::control
