// The `rendered` observation source: the simulator's renderer and the firmware's own
// perception pipeline with the shipped detector and calibration (models/).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/dqn/test_util.hpp"
#include "tools/dqn/observation.hpp"
#include "tools/dqn/rendered_observation.hpp"

namespace parallax::dqn {
namespace {

using test::room_with_pillar;
using test::shipped_models;

TEST(RenderedObservation, PillarAheadIsInTheCentreSectorNearItsTrueDepth) {
  const sim::World w = room_with_pillar();
  RenderedObservation obs(shipped_models(), config::kDefaultRobot, {},
                          perception::DepthMode::kObjectsOnly, false);
  obs.reset(w, 1);
  const auto d = obs.observe(w, w.start, 0).nearest_m;
  // Eye 0.1 m ahead of the axle: the pillar's front at 3 − 0.15 − 1.1 = 1.75 m.
  EXPECT_NEAR(d[2], 1.75, 0.15);
  EXPECT_EQ(obs.failures(), 0U);
  EXPECT_GE(obs.pipeline().detections().count, 1U);
  // Objects only: the walls are not obstacles; the outer sectors see nothing.
  EXPECT_DOUBLE_EQ(d[0], 5.0);
  EXPECT_DOUBLE_EQ(d[4], 5.0);
}

TEST(RenderedObservation, FusedModeAlsoSeesTheWallBehind) {
  sim::World w = room_with_pillar();
  w.obstacles.clear();
  RenderedObservation obs(shipped_models(), config::kDefaultRobot, {},
                          perception::DepthMode::kFused, false);
  obs.reset(w, 1);
  // Facing the wall at x = 6 from x = 4: the eye is 1.9 m from it.
  const auto d = obs.observe(w, {4, 3, 0}, 0).nearest_m;
  EXPECT_NEAR(d[2], 1.9, 0.2);
}

TEST(RenderedObservation, RefusesAMissingModelsFolder) {
  RenderedModels m;
  EXPECT_NE(m.load("/nonexistent"), "");
}

}  // namespace
}  // namespace parallax::dqn
