// Same seed → same training curve, bit for bit, single-threaded.
#include <gtest/gtest.h>

#include "sim_hal/world/make_world.hpp"
#include "tools/dqn/trainer.hpp"

namespace parallax::dqn {
namespace {

TrainResult short_run(std::uint64_t seed, bool shield = false) {
  TrainInputs in;
  in.env.use_shield = shield;
  in.worlds.push_back(*sim::make_world("paper6x6").world);
  in.trainer.episodes = 12;
  in.seed = seed;
  in.progress = false;
  return train(in);
}

TEST(Trainer, SameSeedSameCurveBitForBit) {
  const TrainResult a = short_run(3);
  const TrainResult b = short_run(3);
  ASSERT_EQ(a.episode_rewards.size(), 12U);
  EXPECT_EQ(a.episode_rewards, b.episode_rewards);
  EXPECT_EQ(a.env_steps, b.env_steps);
  EXPECT_TRUE(a.best.w2.isApprox(b.best.w2, 0.0F) || a.best.w2 == b.best.w2);
  const TrainResult c = short_run(4);
  EXPECT_NE(a.episode_rewards, c.episode_rewards);
}

// The shielded learner (masked acting and masked targets) is deterministic too, and the
// shield changes the curve.
TEST(Trainer, ShieldedRunIsDeterministic) {
  const TrainResult a = short_run(3, true);
  const TrainResult b = short_run(3, true);
  EXPECT_EQ(a.episode_rewards, b.episode_rewards);
  EXPECT_NE(a.episode_rewards, short_run(3, false).episode_rewards);
}

}  // namespace
}  // namespace parallax::dqn
