// The environment with walkers: reactive ones stepped with the robot, collisions classified
// by fault, crowd worlds by seed range.
#include <gtest/gtest.h>

#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/obstacles.hpp"
#include "tools/dqn/env.hpp"
#include "tools/dqn/evaluate.hpp"

namespace parallax::dqn {
namespace {

// The robot stands at (5, 5) facing east; a walker comes at it from the east along y = 5.
sim::World oncoming(sim::WalkerBehaviour b) {
  sim::World w;
  w.name = "oncoming";
  w.size_x_m = 10;
  w.size_y_m = 10;
  w.start = {5, 5, 0};
  w.goal_m = {9, 9};
  w.obstacles.push_back(sim::make_walking_person(1, {{9, 5}, {1, 5}}, 1.0, 3));
  w.obstacles.back().walker = b;
  return w;
}

EnvConfig dynamic_env() {
  EnvConfig c;
  c.dynamic = true;
  c.obs.disparity_noise_px = 0;
  c.obs.dropout = 0;
  c.max_steps = 100;
  return c;
}

StepResult stand_still(NavEnv& env) {
  StepResult r;
  while (!(r = env.step_velocity({0.0, 0.0})).done) {
  }
  return r;
}

TEST(EnvWalkers, BlindWalkerHitsTheStandingRobotNotItsFault) {
  NavEnv env(oncoming(sim::WalkerBehaviour::kBlind), dynamic_env(), 1);
  env.reset();
  const StepResult r = stand_still(env);
  EXPECT_EQ(r.outcome, control::StepOutcome::kCollision);
  EXPECT_FALSE(env.stats().collision_at_fault);
}

TEST(EnvWalkers, ReactiveWalkerGoesAroundTheStandingRobot) {
  NavEnv env(oncoming(sim::WalkerBehaviour::kReactive), dynamic_env(), 1);
  env.reset();
  const StepResult r = stand_still(env);
  EXPECT_TRUE(r.timeout);
  EXPECT_NE(r.outcome, control::StepOutcome::kCollision);
  // It walked past the robot (x < 5 at some time) instead of waiting in front of it.
  double min_x = 1e9;
  for (const sim::Pose2d& p : env.world().obstacles[0].track.poses)
    min_x = std::min(min_x, p.x_m);
  EXPECT_LT(min_x, 4.0);
}

TEST(EnvWalkers, DrivingIntoAPillarIsAtFault) {
  sim::World w = oncoming(sim::WalkerBehaviour::kBlind);
  w.obstacles.clear();
  w.obstacles.push_back(sim::make_pillar(1, {7, 5}, 0.15, 2.0, 1));
  NavEnv env(w, dynamic_env(), 1);
  env.reset();
  StepResult r;
  while (!(r = env.step_velocity({0.3, 0.0})).done) {
  }
  EXPECT_EQ(r.outcome, control::StepOutcome::kCollision);
  EXPECT_TRUE(env.stats().collision_at_fault);
}

TEST(EnvWalkers, ReactiveEpisodesRepeatAfterReset) {
  auto lr = sim::make_world("random:11,moving=2,walkers=reactive");
  ASSERT_TRUE(lr.ok()) << lr.error;
  NavEnv env(*lr.world, dynamic_env(), 5);
  auto episode = [&] {
    env.reset();
    std::vector<double> trace;
    for (int k = 0; k < 60 && !env.done(); ++k) {
      env.step_velocity({0.25, 0.3 * std::sin(0.2 * k)});
      trace.push_back(env.pose().x_m);
      for (const sim::Obstacle& o : env.world().obstacles) {
        const sim::Pose2d p = sim::obstacle_pose_at(o, env.time_s());
        trace.push_back(p.x_m);
        trace.push_back(p.y_m);
      }
    }
    return trace;
  };
  const std::vector<double> a = episode();
  EXPECT_EQ(a, episode());
  EXPECT_GT(a.size(), 30U);
}

TEST(EnvWalkers, CrowdSeedRangesKeepTheirOptions) {
  std::string err;
  const auto crowd = worlds_from_spec("crowd:3-5,n=4,walkers=reactive", err);
  ASSERT_EQ(crowd.size(), 3U) << err;
  EXPECT_EQ(crowd[0].name, "crowd:3,n=4,radius=3,walkers=reactive");
  EXPECT_EQ(crowd[2].name, "crowd:5,n=4,radius=3,walkers=reactive");
  EXPECT_TRUE(worlds_from_spec("crowd:1-2,n=0", err).empty());
  EXPECT_EQ(err, "crowd:1,n=0: n must be 1..20, got 0");
}

}  // namespace
}  // namespace parallax::dqn
