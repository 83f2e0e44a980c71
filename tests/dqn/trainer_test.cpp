// Same seed → same training curve, bit for bit, single-threaded.
#include <gtest/gtest.h>

#include "sim_hal/world/make_world.hpp"
#include "tools/dqn/trainer.hpp"

namespace parallax::dqn {
namespace {

TrainInputs short_inputs(std::uint64_t seed, bool shield = false) {
  TrainInputs in;
  in.env.use_shield = shield;
  in.worlds.push_back(*sim::make_world("paper6x6").world);
  in.trainer.episodes = 12;
  in.seed = seed;
  in.progress = false;
  return in;
}

TrainResult short_run(std::uint64_t seed, bool shield = false) {
  return train(short_inputs(seed, shield));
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

// "The shield teaches" (forbidden proposals stored with a penalty, unmasked targets) is a
// learner of its own: deterministic, and neither the masked learner nor the unshielded one.
TEST(Trainer, ShieldPenaltyRunIsDeterministicAndItsOwnLearner) {
  TrainInputs in = short_inputs(3, true);
  in.trainer.shield_penalty = 30.0;
  const TrainResult a = train(in);
  const TrainResult b = train(in);
  EXPECT_EQ(a.episode_rewards, b.episode_rewards);
  EXPECT_NE(a.episode_rewards, short_run(3, true).episode_rewards);
  EXPECT_NE(a.episode_rewards, short_run(3, false).episode_rewards);
}

// Snapshots come every N episodes and only read the net: the curve is the one without them,
// and the last snapshot is the final net.
TEST(Trainer, SnapshotsComeEveryNEpisodesAndLeaveTheCurveAlone) {
  TrainInputs in = short_inputs(3);
  std::vector<int> at;
  control::PolicyWeights last{};
  in.snapshot_every = 4;
  in.on_snapshot = [&](int episode, const control::PolicyWeights& w) {
    at.push_back(episode);
    last = w;
  };
  const TrainResult a = train(in);
  EXPECT_EQ(at, (std::vector<int>{4, 8, 12}));
  const TrainResult b = short_run(3);
  EXPECT_EQ(a.episode_rewards, b.episode_rewards);
  EXPECT_EQ(a.env_steps, b.env_steps);
  EXPECT_GT(last.w1.cwiseAbs().sum(), 0.0F);
}

}  // namespace
}  // namespace parallax::dqn
