#include "tools/dqn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <random>

#include "tools/dqn/baselines.hpp"
#include "tools/dqn/evaluate.hpp"

namespace parallax::dqn {

QNetImpl::QNetImpl(int hidden, bool duel, int inputs) : dueling(duel) {
  l1 = register_module("l1", torch::nn::Linear(inputs, hidden));
  l2 = register_module("l2", torch::nn::Linear(hidden, hidden));
  l3 = register_module("l3", torch::nn::Linear(hidden, static_cast<int64_t>(control::kActions)));
  if (dueling) value = register_module("value", torch::nn::Linear(hidden, 1));
}

torch::Tensor QNetImpl::forward(torch::Tensor x) {
  x = torch::relu(l1->forward(x));
  x = torch::relu(l2->forward(x));
  if (!dueling) return l3->forward(x);
  const torch::Tensor a = l3->forward(x);
  return value->forward(x) + a - a.mean(1, true);
}

namespace {

// The network's input count for a run's environment (the file's flags decide it).
std::size_t inputs_of(const EnvConfig& e) {
  return control::policy_inputs(NavEnv::policy_flags(e));
}

// Fixed-capacity ring of (s, a, R, s', done, γ^n, shield mask of s') transitions; a state
// is its first inputs_ values (the network's inputs).
class Replay {
 public:
  Replay(std::size_t cap, std::size_t inputs)
      : inputs_(inputs),
        cap_(cap),
        s_(cap * inputs_),
        s2_(cap * inputs_),
        a_(cap),
        r_(cap),
        d_(cap),
        g_(cap),
        m_(cap) {}
  void push(const control::PolicyState& s, std::size_t a, double r, const control::PolicyState& s2,
            bool done, double disc, std::uint8_t mask2) {
    std::copy_n(s.begin(), inputs_, s_.begin() + static_cast<std::ptrdiff_t>(head_ * inputs_));
    std::copy_n(s2.begin(), inputs_, s2_.begin() + static_cast<std::ptrdiff_t>(head_ * inputs_));
    a_[head_] = static_cast<int64_t>(a);
    r_[head_] = static_cast<float>(r);
    d_[head_] = done ? 1.0F : 0.0F;
    g_[head_] = static_cast<float>(disc);
    m_[head_] = mask2;
    head_ = (head_ + 1) % cap_;
    size_ = std::min(size_ + 1, cap_);
  }
  [[nodiscard]] std::size_t size() const { return size_; }
  void sample(std::mt19937_64& rng, std::size_t n, torch::Tensor& s, torch::Tensor& a,
              torch::Tensor& r, torch::Tensor& s2, torch::Tensor& d, torch::Tensor& g,
              torch::Tensor* mask2) {
    s = torch::empty({static_cast<int64_t>(n), static_cast<int64_t>(inputs_)});
    s2 = torch::empty({static_cast<int64_t>(n), static_cast<int64_t>(inputs_)});
    a = torch::empty({static_cast<int64_t>(n), 1}, torch::kInt64);
    r = torch::empty({static_cast<int64_t>(n)});
    d = torch::empty({static_cast<int64_t>(n)});
    g = torch::empty({static_cast<int64_t>(n)});
    float* ps = s.data_ptr<float>();
    float* ps2 = s2.data_ptr<float>();
    int64_t* pa = a.data_ptr<int64_t>();
    float* pr = r.data_ptr<float>();
    float* pd = d.data_ptr<float>();
    float* pg = g.data_ptr<float>();
    float* pm = nullptr;
    if (mask2 != nullptr) {
      *mask2 = torch::empty({static_cast<int64_t>(n), static_cast<int64_t>(control::kActions)});
      pm = mask2->data_ptr<float>();
    }
    std::uniform_int_distribution<std::size_t> u(0, size_ - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = u(rng);
      std::copy_n(s_.begin() + static_cast<std::ptrdiff_t>(k * inputs_), inputs_, ps + i * inputs_);
      std::copy_n(s2_.begin() + static_cast<std::ptrdiff_t>(k * inputs_), inputs_,
                  ps2 + i * inputs_);
      pa[i] = a_[k];
      pr[i] = r_[k];
      pd[i] = d_[k];
      pg[i] = g_[k];
      if (pm != nullptr)
        for (std::size_t b = 0; b < control::kActions; ++b)
          pm[i * control::kActions + b] = (m_[k] >> b) & 1U ? 0.0F : -1e9F;  // additive mask
    }
  }

 private:
  std::size_t inputs_;  // floats per state
  std::size_t cap_, head_ = 0, size_ = 0;
  std::vector<float> s_, s2_;
  std::vector<int64_t> a_;
  std::vector<float> r_, d_, g_;
  std::vector<std::uint8_t> m_;
};

std::uint8_t mask_bits(const control::ShieldResult& r) {
  std::uint8_t m = 0;
  for (std::size_t b = 0; b < control::kActions; ++b)
    if (r.allowed[b]) m = static_cast<std::uint8_t>(m | (1U << b));
  return m;
}

struct Pending {
  control::PolicyState s{};
  std::size_t a = 0;
  double r = 0.0;
};

void copy_params(QNet& from, QNet& to) {
  torch::NoGradGuard ng;
  auto src = from->parameters();
  auto dst = to->parameters();
  for (std::size_t i = 0; i < src.size(); ++i)
    dst[i].copy_(src[i]);
}

std::string fmt_eta(double s) {
  char b[32];
  if (s < 0 || !std::isfinite(s)) return "?";
  std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return b;
}

// The environments of a run: tc.envs of them, each on a world drawn from the training set.
std::vector<std::unique_ptr<NavEnv>> make_envs(const TrainInputs& in, std::mt19937_64& rng,
                                               std::uniform_int_distribution<std::size_t>& uworld) {
  const std::size_t n_envs = static_cast<std::size_t>(std::max(in.trainer.envs, 1));
  std::vector<std::unique_ptr<NavEnv>> envs;
  for (std::size_t i = 0; i < n_envs; ++i)
    envs.push_back(std::make_unique<NavEnv>(in.worlds[in.worlds.size() == 1 ? 0 : uworld(rng)],
                                            in.env, in.seed * 1000 + i,
                                            in.make_source ? in.make_source() : nullptr));
  return envs;
}

// One training run: the networks, the replay memory, the environments and the counters
// that the loop's steps share. Steps run in a fixed order and draw from one RNG, so a run
// is reproducible from its seed.
class Training {
 public:
  // torch's seed is set before: the networks' initial weights come from it.
  explicit Training(const TrainInputs& in)
      : in_(in),
        tc_(in.trainer),
        rng_(in.seed ^ 0xD1B54A32D192ED03ULL),
        uworld_(0, in.worlds.size() - 1),
        n_in_(inputs_of(in.env)),
        net_(tc_.hidden, tc_.dueling, static_cast<int>(n_in_)),
        target_(tc_.hidden, tc_.dueling, static_cast<int>(n_in_)),
        opt_(net_->parameters(), torch::optim::AdamOptions(tc_.learning_rate)),
        mem_(static_cast<std::size_t>(tc_.replay_capacity), n_in_),
        n_envs_(static_cast<std::size_t>(std::max(tc_.envs, 1))),
        vec_(make_envs(in, rng_, uworld_), tc_.threads),
        states_(n_envs_),
        nstep_(n_envs_),
        n_(std::max(tc_.n_step, 1)),
        actions_(n_envs_),
        shield_on_(in.env.use_shield && (in.env.use_memory || in.env.use_grid)),
        teach_(shield_on_ && tc_.shield_penalty > 0.0),  // see TrainerConfig
        shielded_(shield_on_ && !teach_),                // masked exploration and targets
        meta_(
            control::make_policy_meta(in.env.state, in.env.actions, NavEnv::policy_flags(in.env))) {
    if (in.init != nullptr && !tc_.dueling) load_policy_weights(net_, *in.init);
    copy_params(net_, target_);
    for (std::size_t i = 0; i < n_envs_; ++i)
      states_[i] = vec_.env(i).reset();
  }

  TrainResult run() {
    t0_ = std::chrono::steady_clock::now();
    last_print_ = t0_;
    while (episodes_ < tc_.episodes) {
      choose_actions();
      vec_.step(actions_, results_);
      for (std::size_t i = 0; i < n_envs_; ++i) {
        learn_from_step(i, results_[i]);
        if (episodes_ >= tc_.episodes) break;
      }
      print_progress();
    }
    return finish();
  }

 private:
  double epsilon() const {
    const double f =
        std::min(1.0, static_cast<double>(steps_) / std::max(tc_.epsilon_decay_steps, 1));
    return tc_.epsilon_start + f * (tc_.epsilon_end - tc_.epsilon_start);
  }

  // Act: ε-greedy (one batched forward for the greedy ones).
  void choose_actions() {
    torch::NoGradGuard ng;
    torch::Tensor x = torch::empty({static_cast<int64_t>(n_envs_), static_cast<int64_t>(n_in_)});
    float* px = x.data_ptr<float>();
    for (std::size_t i = 0; i < n_envs_; ++i)
      std::copy_n(states_[i].begin(), n_in_, px + i * n_in_);
    const torch::Tensor qv = net_->forward(x).contiguous();
    const torch::Tensor q = qv.argmax(1);
    const int64_t* pq = q.data_ptr<int64_t>();
    const float* pqv = qv.data_ptr<float>();
    const double eps = epsilon();
    for (std::size_t i = 0; i < n_envs_; ++i) {
      const bool explore = u01_(rng_) < eps;
      const std::size_t ra = uact_(rng_);
      const std::size_t greedy = static_cast<std::size_t>(pq[i]);
      if (!shield_on_) {
        actions_[i] = explore ? ra : greedy;
        continue;
      }
      control::QValues qa{};
      std::copy_n(pqv + i * control::kActions, control::kActions, qa.begin());
      actions_[i] = shielded_action(i, qa, explore, ra, greedy);
    }
  }

  // With the shield: teaching replaces a refused proposal by the shield's choice and
  // remembers the refusal as a penalised terminal transition; masking picks among the
  // allowed actions only.
  std::size_t shielded_action(std::size_t i, const control::QValues& qa, bool explore,
                              std::size_t ra, std::size_t greedy) {
    const control::ShieldResult sh = vec_.env(i).shield(qa);
    if (teach_) {
      const std::size_t proposal = explore ? ra : greedy;
      if (sh.allowed[proposal]) return proposal;
      if (sh.any_safe)
        mem_.push(states_[i], proposal, -tc_.shield_penalty, states_[i], true, 1.0, 0x1FU);
      return control::shielded_greedy(qa, sh);
    }
    // Masked: greedy over the allowed actions; exploration picks the ra-th allowed one
    // (cyclically), so the RNG stream is the same as unshielded.
    std::size_t pick = control::shielded_greedy(qa, sh);
    if (explore) {
      pick = ra;
      while (!sh.allowed[pick])
        pick = (pick + 1) % control::kActions;
    }
    return pick;
  }

  // Env i's step: its n-step transitions into the memory, the episode's end, and one
  // optimisation step.
  void learn_from_step(std::size_t i, const StepResult& r) {
    ++steps_;
    auto& q = nstep_[i];
    q.push_back({states_[i], actions_[i], r.reward});
    const bool terminal = r.done && !r.timeout;  // timeouts bootstrap
    // The shield's mask of s' (fallback order without Q: lowest contact-latest index).
    const std::uint8_t mask2 = shielded_ && !terminal ? mask_bits(vec_.env(i).shield({})) : 0x1FU;
    auto emit_front = [&](const control::PolicyState& s2, bool term) {
      double ret = 0.0, g = 1.0;
      for (const Pending& p : q) {
        ret += g * p.r;
        g *= tc_.gamma;
      }
      mem_.push(q.front().s, q.front().a, ret, s2, term, g, mask2);
      q.pop_front();
    };
    if (static_cast<int>(q.size()) >= n_) emit_front(r.state, terminal);
    if (r.done) {
      while (!q.empty())
        emit_front(r.state, terminal);
      end_episode(i);
    } else {
      states_[i] = r.state;
    }
    // One optimisation step per env step once the memory holds a minibatch.
    if (mem_.size() >= static_cast<std::size_t>(tc_.batch_size)) optimise();
  }

  // Env i's episode ended: its outcome, the best policy so far, validation and snapshots,
  // then the next episode (on a new world when there are several).
  void end_episode(std::size_t i) {
    ++episodes_;
    record_outcome(vec_.env(i).stats());
    if (in_.validation_worlds.empty() && episodes_ >= tc_.reward_window) keep_if_best_reward();
    if (!in_.validation_worlds.empty() && tc_.validate_every > 0 &&
        episodes_ % tc_.validate_every == 0)
      validate();
    if (in_.snapshot_every > 0 && in_.on_snapshot && episodes_ % in_.snapshot_every == 0)
      in_.on_snapshot(episodes_, to_policy_weights(net_));
    if (in_.worlds.size() > 1) vec_.env(i).set_world(in_.worlds[uworld_(rng_)]);
    states_[i] = vec_.env(i).reset();
  }

  void record_outcome(const EpisodeStats& st) {
    const bool ok = st.outcome == control::StepOutcome::kGoal;
    res_.episode_rewards.push_back(st.total_reward);
    res_.episode_outcomes.push_back(ok                                               ? 2
                                    : st.outcome == control::StepOutcome::kCollision ? 1
                                                                                     : 0);
    if (ok && res_.first_success_episode < 0) res_.first_success_episode = episodes_;
    successes_in_window_ += ok ? 1 : 0;
    const int w = tc_.success_window;
    if (episodes_ > w && res_.episode_outcomes[static_cast<std::size_t>(episodes_ - 1 - w)] == 2)
      --successes_in_window_;
    if (res_.episodes_to_90pct < 0 && episodes_ >= w && successes_in_window_ * 10 >= 9 * w)
      res_.episodes_to_90pct = episodes_;
  }

  // Best by rolling mean reward (without validation worlds).
  void keep_if_best_reward() {
    double sum = 0;
    for (int k = 0; k < tc_.reward_window; ++k)
      sum += res_.episode_rewards[static_cast<std::size_t>(episodes_ - 1 - k)];
    if (sum / tc_.reward_window > best_roll_) {
      best_roll_ = sum / tc_.reward_window;
      res_.best = to_policy_weights(net_);
      res_.best_episode = episodes_;
      res_.best_reason = "rolling mean reward " + std::to_string(best_roll_);
    }
  }

  // Best by success on the validation worlds, collisions counting half against it.
  void validate() {
    val_policy_.set(to_policy_weights(net_), meta_);
    DqnController c(val_policy_);
    EnvConfig vcfg = in_.env;
    vcfg.use_shield = vcfg.use_shield || in_.validate_with_shield;
    const EvalSummary s = evaluate(in_.validation_worlds, c, vcfg, 777, false, in_.make_source);
    const double score = s.success_rate - 0.5 * s.collision_rate;
    if (score > res_.best_validation_success) {
      res_.best_validation_success = score;
      res_.best = to_policy_weights(net_);
      res_.best_episode = episodes_;
      res_.best_reason = "validation success " + std::to_string(s.success_rate) + ", collisions " +
                         std::to_string(s.collision_rate);
    }
    if (in_.progress)
      std::fprintf(stderr, "  validate @%d: success %.1f%% collision %.1f%%\n", episodes_,
                   100 * s.success_rate, 100 * s.collision_rate);
  }

  // One gradient step on a minibatch from the memory; the target net follows every
  // target_sync_steps.
  void optimise() {
    torch::Tensor s, a, rw, s2, d, g, m2;
    mem_.sample(rng_, static_cast<std::size_t>(tc_.batch_size), s, a, rw, s2, d, g,
                shielded_ ? &m2 : nullptr);
    torch::Tensor y;
    {
      torch::NoGradGuard ng;
      torch::Tensor next;
      // With the shield, the max runs over the actions allowed in s' only.
      if (tc_.double_dqn) {
        torch::Tensor qn = net_->forward(s2);
        if (shielded_) qn = qn + m2;
        const torch::Tensor a2 = qn.argmax(1, true);
        next = target_->forward(s2).gather(1, a2).squeeze(1);
      } else {
        torch::Tensor qt = target_->forward(s2);
        if (shielded_) qt = qt + m2;
        next = std::get<0>(qt.max(1));
      }
      y = rw + g * (1 - d) * next;
    }
    const torch::Tensor qsa = net_->forward(s).gather(1, a).squeeze(1);
    const torch::Tensor loss = tc_.huber ? torch::smooth_l1_loss(qsa, y) : torch::mse_loss(qsa, y);
    opt_.zero_grad();
    loss.backward();
    if (tc_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(net_->parameters(), tc_.grad_clip);
    opt_.step();
    ++opt_steps_;
    loss_ema_ =
        opt_steps_ == 1 ? loss.item<double>() : 0.99 * loss_ema_ + 0.01 * loss.item<double>();
    if (opt_steps_ % tc_.target_sync_steps == 0) copy_params(net_, target_);
  }

  void print_progress() {
    const auto now = std::chrono::steady_clock::now();
    if (!in_.progress || !(std::chrono::duration<double>(now - last_print_).count() > 5.0 ||
                           episodes_ >= tc_.episodes))
      return;
    last_print_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const int w = std::min(episodes_, tc_.success_window);
    std::fprintf(stderr,
                 "[train] episode %d/%d | success(last %d) %.0f%% | eps %.3f | loss %.3g | "
                 "%.0f steps/s | ETA %s\n",
                 episodes_, tc_.episodes, w, w > 0 ? 100.0 * successes_in_window_ / w : 0.0,
                 epsilon(), loss_ema_, static_cast<double>(steps_) / std::max(el, 1e-9),
                 fmt_eta(episodes_ > 0 ? el / episodes_ * (tc_.episodes - episodes_) : -1).c_str());
  }

  TrainResult finish() {
    res_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    res_.env_steps = steps_;
    res_.env_steps_per_s = static_cast<double>(steps_) / std::max(res_.wall_s, 1e-9);
    res_.final_loss = loss_ema_;
    if (res_.best_reason.empty()) {
      res_.best = to_policy_weights(net_);
      res_.best_reason = "final";
      res_.best_episode = episodes_;
    }
    return std::move(res_);
  }

  const TrainInputs& in_;
  const TrainerConfig& tc_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
  std::uniform_int_distribution<std::size_t> uact_{0, control::kActions - 1};
  std::uniform_int_distribution<std::size_t> uworld_;
  std::size_t n_in_;  // the network's inputs: 7, or 12 with the motion state
  QNet net_;
  QNet target_;
  torch::optim::Adam opt_;
  Replay mem_;
  std::size_t n_envs_;
  VecEnv vec_;
  std::vector<control::PolicyState> states_;
  std::vector<std::deque<Pending>> nstep_;
  const int n_;
  std::vector<std::size_t> actions_;
  std::vector<StepResult> results_;
  const bool shield_on_, teach_, shielded_;
  const control::PolicyMeta meta_;
  control::Policy val_policy_;

  TrainResult res_;
  std::chrono::steady_clock::time_point t0_, last_print_;
  long long steps_ = 0, opt_steps_ = 0;
  double loss_ema_ = 0.0;
  int episodes_ = 0, successes_in_window_ = 0;
  double best_roll_ = -1e300;
};

}  // namespace

TrainResult train(const TrainInputs& in) {
  torch::manual_seed(in.seed);
  at::set_num_threads(1);
  Training training(in);
  return training.run();
}

}  // namespace parallax::dqn
