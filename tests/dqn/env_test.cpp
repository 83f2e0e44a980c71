#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/obstacles.hpp"
#include "tests/dqn/test_util.hpp"
#include "tools/dqn/baselines.hpp"
#include "tools/dqn/env.hpp"
#include "tools/dqn/evaluate.hpp"

#include <cstdio>
#include <cstdlib>

namespace parallax::dqn {
namespace {

using test::empty_world;

EnvConfig quiet() {
  EnvConfig c;
  c.obs.disparity_noise_px = 0;
  c.obs.dropout = 0;
  return c;
}

TEST(Observation, PillarAheadIsInTheCentreSectorAtItsDepth) {
  sim::World w = empty_world();
  w.obstacles.push_back(sim::make_pillar(1, {4, 5}, 0.15, 2.0, 1));
  AnalyticObsConfig oc = quiet().obs;
  oc.include_walls = false;
  AnalyticObservation obs(config::kDefaultRobot, {}, oc, false);
  obs.reset(w, 1);
  const auto d = obs.observe(w, {1, 5, 0}, 0).nearest_m;
  // Eye 0.1 m ahead: depth 4 − 0.15 − 1.1 = 2.75 m.
  EXPECT_NEAR(d[2], 2.75, 1e-9);
  EXPECT_DOUBLE_EQ(d[0], 5.0);
  EXPECT_DOUBLE_EQ(d[4], 5.0);
  // Turned left by 25°: the pillar moves to the right half of the image.
  const auto r = obs.observe(w, {1, 5, 25 * M_PI / 180}, 0).nearest_m;
  EXPECT_LT(r[3] + r[4], 9.9);
  EXPECT_DOUBLE_EQ(r[0], 5.0);
}

// Stereo's left-border half-occlusion (AnalyticObsConfig::half_occlusion): a near pillar at
// the left image border (columns 0–55 px, depth 0.4 m: no right-image match left of
// fx·T/Z ≈ 69 px) is not measured; the same pillar at the right border is.
TEST(Observation, HalfOcclusionHidesANearObstacleAtTheLeftBorderOnly) {
  AnalyticObsConfig oc = quiet().obs;
  oc.include_walls = false;
  AnalyticObsConfig occl = oc;
  occl.half_occlusion = true;
  for (const double side : {1.0, -1.0}) {
    sim::World w = empty_world();
    const double lat = side * 0.45 * std::tan(30.0 * M_PI / 180.0);
    w.obstacles.push_back(sim::make_pillar(1, {1.1 + 0.45, 5 + lat}, 0.05, 2.0, 1));
    AnalyticObservation all(config::kDefaultRobot, {}, oc, false);
    AnalyticObservation stereo(config::kDefaultRobot, {}, occl, false);
    all.reset(w, 1);
    stereo.reset(w, 1);
    const std::size_t edge = side > 0 ? 0 : 4;
    EXPECT_LT(all.observe(w, {1, 5, 0}, 0).nearest_m[edge], 0.5) << "side " << side;
    const double z = stereo.observe(w, {1, 5, 0}, 0).nearest_m[edge];
    if (side > 0) {
      EXPECT_DOUBLE_EQ(z, 5.0);
    } else {
      EXPECT_LT(z, 0.5);
    }
  }
}

TEST(Observation, WallsAreSeenAtTheirDepth) {
  sim::World w = empty_world();
  AnalyticObservation obs(config::kDefaultRobot, {}, quiet().obs, false);
  obs.reset(w, 1);
  const auto d = obs.observe(w, {7, 5, 0}, 0).nearest_m;  // wall at x = 10, eye at 7.1
  EXPECT_NEAR(d[2], 2.9, 1e-9);
  EXPECT_NEAR(d[0], 2.9, 1e-9);
}

TEST(Env, DrivesStraightToTheGoalInAnEmptyWorld) {
  NavEnv env(empty_world(), quiet(), 1);
  env.reset();
  StepResult r;
  int steps = 0;
  while (!(r = env.step(2)).done)
    ++steps;
  EXPECT_EQ(r.outcome, control::StepOutcome::kGoal);
  EXPECT_DOUBLE_EQ(r.reward, 300.0);
  // 7.75 m at 0.5 m/s after a 0.5 s ramp ≈ 15.75 s.
  EXPECT_NEAR(steps, 157, 3);
  EXPECT_NEAR(env.stats().path_length_m, 7.75, 0.06);
}

TEST(Env, CollisionEndsTheEpisodeAtContact) {
  sim::World w = empty_world();
  w.obstacles.push_back(sim::make_pillar(1, {4, 5}, 0.15, 2.0, 1));
  NavEnv env(w, quiet(), 1);
  env.reset();
  StepResult r;
  while (!(r = env.step(2)).done) {
  }
  EXPECT_EQ(r.outcome, control::StepOutcome::kCollision);
  EXPECT_DOUBLE_EQ(r.reward, -100.0);
  EXPECT_NEAR(env.pose().x_m, 4 - 0.35, 1e-6);
}

// The environment's collision check and its shield take the robot description's footprint.
TEST(Env, ARobotWithAWiderFootprintTouchesThePillarSooner) {
  sim::World w = empty_world();
  w.obstacles.push_back(sim::make_pillar(1, {4, 5}, 0.15, 2.0, 1));
  EnvConfig c = quiet();
  c.robot.chassis.footprint_radius_m = 0.30;
  NavEnv env(w, c, 1);
  EXPECT_DOUBLE_EQ(env.config().shield.footprint_radius_m, 0.30);
  env.reset();
  StepResult r;
  while (!(r = env.step(2)).done) {
  }
  EXPECT_EQ(r.outcome, control::StepOutcome::kCollision);
  EXPECT_NEAR(env.pose().x_m, 4 - 0.45, 1e-6);
}

TEST(Env, TimeoutAfterMaxSteps) {
  EnvConfig c = quiet();
  c.max_steps = 20;
  NavEnv env(empty_world(), c, 1);
  env.reset();
  StepResult r;
  int n = 0;
  while (!(r = env.step(0)).done)
    ++n;
  EXPECT_TRUE(r.timeout);
  EXPECT_EQ(n + 1, 20);
}

TEST(Env, SameSeedSameTrajectoryAndVecEnvMatchesSerial) {
  auto lr = sim::make_world("paper6x6");
  ASSERT_TRUE(lr.ok());
  auto run = [&](int threads) {
    std::vector<std::unique_ptr<NavEnv>> envs;
    for (int i = 0; i < 3; ++i)
      envs.push_back(std::make_unique<NavEnv>(*lr.world, EnvConfig{}, 7 + i));
    VecEnv v(std::move(envs), threads);
    for (std::size_t i = 0; i < v.size(); ++i)
      v.env(i).reset();
    std::vector<StepResult> out;
    std::vector<float> trace;
    for (int k = 0; k < 40; ++k) {
      v.step({static_cast<std::size_t>(k % 5), 1, 3}, out);
      for (const auto& r : out)
        trace.insert(trace.end(), r.state.begin(), r.state.end());
    }
    return trace;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_EQ(run(1), run(2));
}

TEST(WorldsFromSpec, SeedRangesOfRandomWorldsAndClutterCoursesKeepTheirOptions) {
  std::string err;
  const auto random = worlds_from_spec("random:3-5,obstacles=4", err);
  ASSERT_EQ(random.size(), 3u) << err;
  EXPECT_EQ(random[0].name, "random:3,size=6x6,obstacles=4,moving=0");
  EXPECT_EQ(random[2].name, "random:5,size=6x6,obstacles=4,moving=0");
  const auto clutter = worlds_from_spec("clutter:1-3,density=0.5", err);
  ASSERT_EQ(clutter.size(), 3u) << err;
  EXPECT_EQ(clutter[0].name, "clutter:1,density=0.5,length=10,width=4.5");
  EXPECT_EQ(clutter[2].name, "clutter:3,density=0.5,length=10,width=4.5");
  EXPECT_EQ(worlds_from_spec("clutter:7", err).size(), 1u);
  EXPECT_TRUE(worlds_from_spec("clutter:5-2", err).empty());
  EXPECT_EQ(err, "bad seed range in clutter:5-2");
  EXPECT_TRUE(worlds_from_spec("clutter:1-2,width=1", err).empty());
  EXPECT_EQ(err, "clutter:1,width=1: width must be 3..10, got 1");
}

TEST(WorldsFromSpec, PlusJoinsSpecsInOrderAndRefusesABadPart) {
  std::string err;
  const auto mixed = worlds_from_spec("random:3-4+clutter:1-2,density=0.5+paper6x6", err);
  ASSERT_EQ(mixed.size(), 5u) << err;
  EXPECT_EQ(mixed[0].name, "random:3,size=6x6,obstacles=8,moving=0");
  EXPECT_EQ(mixed[2].name, "clutter:1,density=0.5,length=10,width=4.5");
  EXPECT_EQ(mixed[4].name, "paper6x6");
  EXPECT_TRUE(worlds_from_spec("random:3-4+clutter:5-2", err).empty());
  EXPECT_EQ(err, "bad seed range in clutter:5-2");
}

}  // namespace
}  // namespace parallax::dqn
