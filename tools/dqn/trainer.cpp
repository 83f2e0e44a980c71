#include "tools/dqn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <random>

#include "tools/dqn/baselines.hpp"
#include "tools/dqn/evaluate.hpp"

namespace parallax::dqn {

QNetImpl::QNetImpl(int hidden, bool duel) : dueling(duel) {
  l1 = register_module("l1", torch::nn::Linear(static_cast<int64_t>(control::kStateSize), hidden));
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

constexpr std::size_t kS = control::kStateSize;

// Fixed-capacity ring of (s, a, R, s', done, γ^n, shield mask of s') transitions.
class Replay {
 public:
  explicit Replay(std::size_t cap)
      : cap_(cap), s_(cap * kS), s2_(cap * kS), a_(cap), r_(cap), d_(cap), g_(cap), m_(cap) {}
  void push(const control::PolicyState& s, std::size_t a, double r, const control::PolicyState& s2,
            bool done, double disc, std::uint8_t mask2) {
    std::copy(s.begin(), s.end(), s_.begin() + static_cast<std::ptrdiff_t>(head_ * kS));
    std::copy(s2.begin(), s2.end(), s2_.begin() + static_cast<std::ptrdiff_t>(head_ * kS));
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
    s = torch::empty({static_cast<int64_t>(n), static_cast<int64_t>(kS)});
    s2 = torch::empty({static_cast<int64_t>(n), static_cast<int64_t>(kS)});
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
      std::copy_n(s_.begin() + static_cast<std::ptrdiff_t>(k * kS), kS, ps + i * kS);
      std::copy_n(s2_.begin() + static_cast<std::ptrdiff_t>(k * kS), kS, ps2 + i * kS);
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

}  // namespace

TrainResult train(const TrainInputs& in) {
  const TrainerConfig& tc = in.trainer;
  torch::manual_seed(in.seed);
  at::set_num_threads(1);
  std::mt19937_64 rng(in.seed ^ 0xD1B54A32D192ED03ULL);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> uact(0, control::kActions - 1);
  std::uniform_int_distribution<std::size_t> uworld(0, in.worlds.size() - 1);

  QNet net(tc.hidden, tc.dueling);
  QNet target(tc.hidden, tc.dueling);
  if (in.init != nullptr && !tc.dueling) load_policy_weights(net, *in.init);
  copy_params(net, target);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(tc.learning_rate));
  Replay mem(static_cast<std::size_t>(tc.replay_capacity));

  const std::size_t n_envs = static_cast<std::size_t>(std::max(tc.envs, 1));
  std::vector<std::unique_ptr<NavEnv>> envs;
  for (std::size_t i = 0; i < n_envs; ++i)
    envs.push_back(std::make_unique<NavEnv>(in.worlds[in.worlds.size() == 1 ? 0 : uworld(rng)],
                                            in.env, in.seed * 1000 + i,
                                            in.make_source ? in.make_source() : nullptr));
  VecEnv vec(std::move(envs), tc.threads);
  std::vector<control::PolicyState> states(n_envs);
  std::vector<std::deque<Pending>> nstep(n_envs);
  for (std::size_t i = 0; i < n_envs; ++i)
    states[i] = vec.env(i).reset();

  TrainResult res;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  long long steps = 0, opt_steps = 0;
  double loss_ema = 0.0;
  int episodes = 0, successes_in_window = 0;
  double best_roll = -1e300;
  const int n = std::max(tc.n_step, 1);
  std::vector<std::size_t> actions(n_envs);
  std::vector<StepResult> results;
  control::Policy val_policy;
  const bool shield_on = in.env.use_shield && in.env.use_memory;
  const bool teach = shield_on && tc.shield_penalty > 0.0;  // see TrainerConfig
  const bool shielded = shield_on && !teach;                // masked exploration and targets
  const control::PolicyMeta meta =
      control::make_policy_meta(in.env.state, in.env.actions, NavEnv::policy_flags(in.env));

  auto epsilon = [&]() {
    const double f =
        std::min(1.0, static_cast<double>(steps) / std::max(tc.epsilon_decay_steps, 1));
    return tc.epsilon_start + f * (tc.epsilon_end - tc.epsilon_start);
  };

  while (episodes < tc.episodes) {
    // Act: ε-greedy (one batched forward for the greedy ones).
    {
      torch::NoGradGuard ng;
      torch::Tensor x = torch::empty({static_cast<int64_t>(n_envs), static_cast<int64_t>(kS)});
      float* px = x.data_ptr<float>();
      for (std::size_t i = 0; i < n_envs; ++i)
        std::copy(states[i].begin(), states[i].end(), px + i * kS);
      const torch::Tensor qv = net->forward(x).contiguous();
      const torch::Tensor q = qv.argmax(1);
      const int64_t* pq = q.data_ptr<int64_t>();
      const float* pqv = qv.data_ptr<float>();
      const double eps = epsilon();
      for (std::size_t i = 0; i < n_envs; ++i) {
        const bool explore = u01(rng) < eps;
        const std::size_t ra = uact(rng);
        if (!shield_on) {
          actions[i] = explore ? ra : static_cast<std::size_t>(pq[i]);
          continue;
        }
        control::QValues qa{};
        std::copy_n(pqv + i * control::kActions, control::kActions, qa.begin());
        const control::ShieldResult sh = vec.env(i).shield(qa);
        if (teach) {
          const std::size_t proposal = explore ? ra : static_cast<std::size_t>(pq[i]);
          actions[i] = proposal;
          if (!sh.allowed[proposal]) {
            actions[i] = control::shielded_greedy(qa, sh);
            if (sh.any_safe)
              mem.push(states[i], proposal, -tc.shield_penalty, states[i], true, 1.0, 0x1FU);
          }
          continue;
        }
        // Masked: greedy over the allowed actions; exploration picks the ra-th allowed one
        // (cyclically), so the RNG stream is the same as unshielded.
        std::size_t pick = control::shielded_greedy(qa, sh);
        if (explore) {
          pick = ra;
          while (!sh.allowed[pick])
            pick = (pick + 1) % control::kActions;
        }
        actions[i] = pick;
      }
    }
    vec.step(actions, results);
    for (std::size_t i = 0; i < n_envs; ++i) {
      const StepResult& r = results[i];
      ++steps;
      auto& q = nstep[i];
      q.push_back({states[i], actions[i], r.reward});
      const bool terminal = r.done && !r.timeout;  // timeouts bootstrap
      // The shield's mask of s' (fallback order without Q: lowest contact-latest index).
      const std::uint8_t mask2 = shielded && !terminal ? mask_bits(vec.env(i).shield({})) : 0x1FU;
      auto emit_front = [&](const control::PolicyState& s2, bool term) {
        double ret = 0.0, g = 1.0;
        for (const Pending& p : q) {
          ret += g * p.r;
          g *= tc.gamma;
        }
        mem.push(q.front().s, q.front().a, ret, s2, term, g, mask2);
        q.pop_front();
      };
      if (static_cast<int>(q.size()) >= n) emit_front(r.state, terminal);
      if (r.done) {
        while (!q.empty())
          emit_front(r.state, terminal);
        ++episodes;
        const EpisodeStats& st = vec.env(i).stats();
        const bool ok = st.outcome == control::StepOutcome::kGoal;
        res.episode_rewards.push_back(st.total_reward);
        res.episode_outcomes.push_back(ok                                               ? 2
                                       : st.outcome == control::StepOutcome::kCollision ? 1
                                                                                        : 0);
        if (ok && res.first_success_episode < 0) res.first_success_episode = episodes;
        successes_in_window += ok ? 1 : 0;
        const int w = tc.success_window;
        if (episodes > w && res.episode_outcomes[static_cast<std::size_t>(episodes - 1 - w)] == 2)
          --successes_in_window;
        if (res.episodes_to_90pct < 0 && episodes >= w && successes_in_window * 10 >= 9 * w)
          res.episodes_to_90pct = episodes;
        // Best by rolling mean reward (without validation worlds).
        if (in.validation_worlds.empty() && episodes >= tc.reward_window) {
          double sum = 0;
          for (int k = 0; k < tc.reward_window; ++k)
            sum += res.episode_rewards[static_cast<std::size_t>(episodes - 1 - k)];
          if (sum / tc.reward_window > best_roll) {
            best_roll = sum / tc.reward_window;
            res.best = to_policy_weights(net);
            res.best_episode = episodes;
            res.best_reason = "rolling mean reward " + std::to_string(best_roll);
          }
        }
        if (!in.validation_worlds.empty() && tc.validate_every > 0 &&
            episodes % tc.validate_every == 0) {
          val_policy.set(to_policy_weights(net), meta);
          DqnController c(val_policy);
          EnvConfig vcfg = in.env;
          vcfg.use_shield = vcfg.use_shield || in.validate_with_shield;
          const EvalSummary s = evaluate(in.validation_worlds, c, vcfg, 777, false, in.make_source);
          const double score = s.success_rate - 0.5 * s.collision_rate;
          if (score > res.best_validation_success) {
            res.best_validation_success = score;
            res.best = to_policy_weights(net);
            res.best_episode = episodes;
            res.best_reason = "validation success " + std::to_string(s.success_rate) +
                              ", collisions " + std::to_string(s.collision_rate);
          }
          if (in.progress)
            std::fprintf(stderr, "  validate @%d: success %.1f%% collision %.1f%%\n", episodes,
                         100 * s.success_rate, 100 * s.collision_rate);
        }
        if (in.snapshot_every > 0 && in.on_snapshot && episodes % in.snapshot_every == 0)
          in.on_snapshot(episodes, to_policy_weights(net));
        if (in.worlds.size() > 1) vec.env(i).set_world(in.worlds[uworld(rng)]);
        states[i] = vec.env(i).reset();
      } else {
        states[i] = r.state;
      }
      // One optimisation step per env step once the memory holds a minibatch.
      if (mem.size() >= static_cast<std::size_t>(tc.batch_size)) {
        torch::Tensor s, a, rw, s2, d, g, m2;
        mem.sample(rng, static_cast<std::size_t>(tc.batch_size), s, a, rw, s2, d, g,
                   shielded ? &m2 : nullptr);
        torch::Tensor y;
        {
          torch::NoGradGuard ng;
          torch::Tensor next;
          // With the shield, the max runs over the actions allowed in s' only.
          if (tc.double_dqn) {
            torch::Tensor qn = net->forward(s2);
            if (shielded) qn = qn + m2;
            const torch::Tensor a2 = qn.argmax(1, true);
            next = target->forward(s2).gather(1, a2).squeeze(1);
          } else {
            torch::Tensor qt = target->forward(s2);
            if (shielded) qt = qt + m2;
            next = std::get<0>(qt.max(1));
          }
          y = rw + g * (1 - d) * next;
        }
        const torch::Tensor qsa = net->forward(s).gather(1, a).squeeze(1);
        const torch::Tensor loss =
            tc.huber ? torch::smooth_l1_loss(qsa, y) : torch::mse_loss(qsa, y);
        opt.zero_grad();
        loss.backward();
        if (tc.grad_clip > 0) torch::nn::utils::clip_grad_norm_(net->parameters(), tc.grad_clip);
        opt.step();
        ++opt_steps;
        loss_ema =
            opt_steps == 1 ? loss.item<double>() : 0.99 * loss_ema + 0.01 * loss.item<double>();
        if (opt_steps % tc.target_sync_steps == 0) copy_params(net, target);
      }
      if (episodes >= tc.episodes) break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (in.progress && (std::chrono::duration<double>(now - last_print).count() > 5.0 ||
                        episodes >= tc.episodes)) {
      last_print = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      const int w = std::min(episodes, tc.success_window);
      std::fprintf(stderr,
                   "[train] episode %d/%d | success(last %d) %.0f%% | eps %.3f | loss %.3g | "
                   "%.0f steps/s | ETA %s\n",
                   episodes, tc.episodes, w, w > 0 ? 100.0 * successes_in_window / w : 0.0,
                   epsilon(), loss_ema, static_cast<double>(steps) / std::max(el, 1e-9),
                   fmt_eta(episodes > 0 ? el / episodes * (tc.episodes - episodes) : -1).c_str());
    }
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.env_steps = steps;
  res.env_steps_per_s = static_cast<double>(steps) / std::max(res.wall_s, 1e-9);
  res.final_loss = loss_ema;
  if (res.best_reason.empty()) {
    res.best = to_policy_weights(net);
    res.best_reason = "final";
    res.best_episode = episodes;
  }
  return res;
}

}  // namespace parallax::dqn
