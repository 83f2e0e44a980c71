// The DQN trainer (libtorch, CPU): replay memory, policy and target networks
// 7 (or 12, the motion state) → 32 → 32 → 5 ReLU (optionally dueling), ε-greedy linear in env
// steps, Adam, MSE (or Huber), one optimisation step per environment step once the memory holds a
// minibatch, hard target copy every target_sync_steps optimiser steps, optional Double DQN and
// n-step returns. Deterministic by seed single-threaded (torch::manual_seed, one intra-op thread,
// our own RNG for ε, replay sampling and world draws).
#pragma once

#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "firmware/control/policy.hpp"
#include "tools/dqn/dqn_config.hpp"
#include "tools/dqn/env.hpp"
#include "tools/dqn/evaluate.hpp"

namespace parallax::dqn {

struct QNetImpl : torch::nn::Module {
  // `inputs`: the paper's 7, or control::kMotionStateSize for the motion state.
  QNetImpl(int hidden, bool dueling, int inputs = static_cast<int>(control::kStateSize));
  torch::Tensor forward(torch::Tensor x);
  torch::nn::Linear l1{nullptr}, l2{nullptr}, l3{nullptr}, value{nullptr};
  bool dueling = false;
};
TORCH_MODULE(QNet);

// Plain or dueling net → the firmware's weights (dueling head folded; a 12-input net's last
// five input columns into w1_motion).
control::PolicyWeights to_policy_weights(QNet& net);
// The firmware's weights → a plain (not dueling) net: warm starts from a shipped file.
void load_policy_weights(QNet& net, const control::PolicyWeights& w);
// Writes a .pxpl file; returns an error message, empty on success.
std::string write_policy_file(const std::string& path, const control::PolicyWeights& w,
                              const control::PolicyMeta& m);

struct TrainResult {
  int first_success_episode = -1;  // 1-based; −1 = never
  int episodes_to_90pct = -1;      // first episode whose rolling success (window) ≥ 90 %
  double wall_s = 0.0;
  long long env_steps = 0;
  double env_steps_per_s = 0.0;
  std::vector<double> episode_rewards;
  std::vector<int> episode_outcomes;  // 0 timeout, 1 collision, 2 goal
  control::PolicyWeights best{};
  std::string best_reason;
  int best_episode = 0;
  double best_validation_success = -1.0;
  double final_loss = 0.0;
};

struct TrainInputs {
  std::vector<sim::World> worlds;             // episodes draw uniformly from these
  std::vector<sim::World> validation_worlds;  // optional, for picking the best policy
  EnvConfig env{};
  TrainerConfig trainer{};
  std::uint64_t seed = 1;
  bool progress = true;
  // Validation (model selection) runs with the action shield on although training does not
  // (the shield is then part of the deployed controller).
  bool validate_with_shield = false;
  // Warm start: the policy (and target) net begin with these weights (plain nets only).
  const control::PolicyWeights* init = nullptr;
  // Observation source of the training and validation environments; empty = analytic.
  SourceFactory make_source;
  // Checkpoints: every snapshot_every episodes (0 = never) the current net's weights are
  // handed to on_snapshot (read-only: the run's RNG streams and curve are unchanged), so
  // selection can be redone afterwards with any evaluation set or shield.
  int snapshot_every = 0;
  std::function<void(int episode, const control::PolicyWeights&)> on_snapshot;
};

TrainResult train(const TrainInputs& in);

}  // namespace parallax::dqn
