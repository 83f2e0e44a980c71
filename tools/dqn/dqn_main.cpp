// parallax-dqn: train-dqn, eval-policy, torch-golden (see tools/dqn/README.md).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "sim_hal/world/clearance.hpp"
#include "tools/dqn/baselines.hpp"
#include "tools/dqn/evaluate.hpp"
#include "tools/dqn/observation_gap.hpp"
#include "tools/dqn/plots.hpp"
#include "tools/dqn/rendered_observation.hpp"
#include "tools/dqn/trainer.hpp"

namespace {

using namespace parallax;
using namespace parallax::dqn;
using nlohmann::json;

struct Args {
  std::map<std::string, std::string> kv;
  // The option read last: numbers are parsed with std::stoi/stod right after get(), so a
  // value that is not a number is reported against this option (main's catch).
  mutable std::string last_key;
  bool has(const std::string& k) const { return kv.count(k) != 0; }
  std::string get(const std::string& k, const std::string& d = "") const {
    last_key = k;
    auto it = kv.find(k);
    return it == kv.end() ? d : it->second;
  }
};

Args parse(int argc, char** argv, int from) {
  Args a;
  for (int i = from; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0) continue;
    k = k.substr(2);
    if (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0)
      a.kv[k] = argv[++i];
    else
      a.kv[k] = "1";
  }
  return a;
}

int fail(const std::string& m) {
  std::fprintf(stderr, "parallax-dqn: error: %s\n", m.c_str());
  return 1;
}

// Environment options shared by train-dqn and eval-policy (the policy needs the state it
// was trained on: memory on/off and its horizon). `shield_preset` is --shield-config's
// default. Returns an error message, empty if none.
std::string env_options(const Args& a, EnvConfig& e, const char* shield_preset) {
  e.use_memory = !a.has("no-memory");
  if (a.has("memory-horizon")) e.memory.horizon_s = std::stod(a.get("memory-horizon"));
  if (a.has("proximity-gain")) e.shaping.proximity_gain = std::stod(a.get("proximity-gain"));
  if (a.has("proximity-range")) e.shaping.proximity_range_m = std::stod(a.get("proximity-range"));
  if (a.has("heading-gain")) e.reward.heading_gain = std::stod(a.get("heading-gain"));
  if (a.has("max-range")) e.state.max_range_m = std::stod(a.get("max-range"));
  e.use_shield = a.has("shield");
  // --shield-config deployed: the firmware's shield (eval-policy's default: what the robot
  // runs); bare: ShieldConfig's defaults, every option off (train-dqn's default: the shipped
  // policy was selected with it, and the deployed shield's 0.10 m margin leaves 300-step
  // training episodes timing out on paper6x6). The options below then change single fields.
  const std::string preset = a.get("shield-config", shield_preset);
  if (preset == "deployed") {
    e.shield = control::deployed_shield_config();
  } else if (preset != "bare") {
    return "--shield-config must be deployed or bare";
  }
  if (a.has("shield-horizon")) e.shield.horizon_s = std::stod(a.get("shield-horizon"));
  if (a.has("shield-margin")) e.shield.margin_m = std::stod(a.get("shield-margin"));
  if (a.has("shield-levels")) e.shield.speed_levels = std::stoi(a.get("shield-levels"));
  if (a.has("shield-memory")) e.shield.memory_horizon_s = std::stod(a.get("shield-memory"));
  if (a.has("shield-memory-keep"))
    e.shield.memory_keep_within_m = std::stod(a.get("shield-memory-keep"));
  if (a.has("memory-keep")) e.memory.keep_within_m = std::stod(a.get("memory-keep"));
  if (a.has("shield-memory-body"))
    e.shield.memory_body_depth_m = std::stod(a.get("shield-memory-body"));
  if (a.has("shield-unseen")) e.shield.avoid_unseen = true;
  if (a.has("no-shield-unseen")) e.shield.avoid_unseen = false;
  if (a.has("shield-unseen-exempt"))
    e.shield.unseen_exempt_m = std::stod(a.get("shield-unseen-exempt"));
  if (a.has("shield-turn-in-place")) e.shield.turn_in_place_when_blocked = true;
  if (a.has("no-shield-turn-in-place")) e.shield.turn_in_place_when_blocked = false;
  if (a.has("shield-keep-turn")) e.shield.keep_turn_direction_when_blocked = true;
  if (a.has("no-shield-keep-turn")) e.shield.keep_turn_direction_when_blocked = false;
  if (a.has("half-occlusion")) e.obs.half_occlusion = true;
  // Episode length in 0.1 s decisions (EnvConfig: the paper's 300; eval-policy: kEvalMaxSteps).
  if (a.has("max-steps")) e.max_steps = std::max(1, std::stoi(a.get("max-steps")));
  // The memory clears what the source measures: both eyes' fields with real stereo (the
  // rendered source, the firmware) or the analytic model of its half-occlusion; the left
  // eye's field with the analytic model that sees all of it.
  if (e.obs.half_occlusion || a.get("observation", "analytic") == "rendered")
    e.memory.stereo_baseline_m = e.robot.camera.baseline_m;
  return {};
}

json summary_json(const EvalSummary& s) {
  json j{{"episodes", s.episodes},
         {"success_rate", s.success_rate},
         {"collision_rate", s.collision_rate},
         {"timeout_rate", s.timeout_rate},
         {"path_ratio_median", s.path_ratio_median},
         {"min_clearance_m_median", s.min_clearance_m_median},
         {"time_to_goal_s_median", s.time_to_goal_s_median}};
  json runs = json::array();
  for (const auto& r : s.runs)
    runs.push_back({{"world", r.world},
                    {"outcome", r.outcome == control::StepOutcome::kGoal        ? "goal"
                                : r.outcome == control::StepOutcome::kCollision ? "collision"
                                                                                : "timeout"},
                    {"steps", r.steps},
                    {"path_m", r.path_m},
                    {"shortest_m", r.shortest_m},
                    {"min_clearance_m", r.min_clearance_m}});
  j["runs"] = runs;
  return j;
}

// --observation analytic|rendered [--models DIR] [--depth-mode fused|objects]: rendered =
// the renderer and the firmware's own perception pipeline (tools/dqn/rendered_observation.hpp)
// instead of the analytic model. `models` must outlive the factory; "" or an error.
std::string source_option(const Args& a, const EnvConfig& cfg, RenderedModels& models,
                          SourceFactory& make_source) {
  const std::string obs = a.get("observation", "analytic");
  const std::string dm = a.get("depth-mode", "fused");
  if (dm != "fused" && dm != "objects") return "--depth-mode must be fused or objects";
  const perception::DepthMode mode =
      dm == "objects" ? perception::DepthMode::kObjectsOnly : perception::DepthMode::kFused;
  if (obs == "analytic") return {};
  if (obs != "rendered") return "--observation must be analytic or rendered";
  if (auto e = models.load(a.get("models", "models")); !e.empty()) return e;
  const control::StateConfig state = cfg.state;
  const bool dynamic = cfg.dynamic;
  make_source = [&models, state, mode, dynamic]() {
    return std::make_unique<RenderedObservation>(models, state, mode, dynamic);
  };
  return {};
}

int train_cmd(const Args& a) {
  const std::string world = a.get("world", "paper6x6");
  std::string err;
  TrainInputs in;
  in.worlds = worlds_from_spec(world, err);
  if (in.worlds.empty()) return fail(err);
  if (a.has("validate")) {
    in.validation_worlds = worlds_from_spec(a.get("validate"), err);
    if (in.validation_worlds.empty()) return fail(err);
    in.trainer.validate_every = std::stoi(a.get("validate-every", "50"));
  }
  in.seed = std::stoull(a.get("seed", "1"));
  if (auto e = env_options(a, in.env, "bare"); !e.empty()) return fail(e);
  // --validate-shield: learn without the shield, select (and deploy) with it.
  in.validate_with_shield = a.has("validate-shield");
  if (a.has("gamma")) in.trainer.gamma = std::stod(a.get("gamma"));
  if (a.has("target-sync")) in.trainer.target_sync_steps = std::stoi(a.get("target-sync"));
  if (a.has("eps-end")) in.trainer.epsilon_end = std::stod(a.get("eps-end"));
  in.trainer.episodes = std::stoi(a.get("episodes", "1500"));
  in.trainer.envs = std::stoi(a.get("envs", "1"));
  in.trainer.threads = std::stoi(a.get("threads", "1"));
  // --recipe teach (default): Double DQN, Huber, n-step 3, heading gain 1 + proximity
  // penalty 1, learning with the bare shield teaching (penalty 30): the best first success
  // and learning measured on paper6x6 (tools/dqn/README.md, Table 1). --recipe paper: the
  // paper's learner and reward (MSE, gain 5, no shaping, no shield, 1-step). Single options
  // then change single settings (--no-double, --no-huber, --no-shield remove).
  const std::string recipe = a.get("recipe", "teach");
  if (recipe != "teach" && recipe != "paper") return fail("--recipe must be teach or paper");
  const bool teach = recipe == "teach";
  if (teach) {
    if (!a.has("heading-gain")) in.env.reward.heading_gain = 1.0;
    if (!a.has("proximity-gain")) in.env.shaping.proximity_gain = 1.0;
    if (in.env.use_memory) in.env.use_shield = true;  // the shield needs the memory
  }
  if (a.has("no-shield")) in.env.use_shield = false;
  in.trainer.double_dqn = (teach || a.has("double")) && !a.has("no-double");
  in.trainer.huber = (teach || a.has("huber")) && !a.has("no-huber");
  in.trainer.dueling = a.has("dueling");
  in.trainer.n_step = std::stoi(a.get("nstep", teach ? "3" : "1"));
  if (a.has("eps-decay-steps"))
    in.trainer.epsilon_decay_steps = std::stoi(a.get("eps-decay-steps"));
  if (a.has("lr")) in.trainer.learning_rate = std::stod(a.get("lr"));
  if (a.has("eps-start")) in.trainer.epsilon_start = std::stod(a.get("eps-start"));
  if (a.has("shield-penalty")) {
    in.trainer.shield_penalty = std::stod(a.get("shield-penalty"));
    if (!(in.trainer.shield_penalty > 0.0) || !in.env.use_shield)
      return fail("--shield-penalty R needs R > 0 and the shield (--shield or --recipe teach)");
  } else if (teach && in.env.use_shield) {
    in.trainer.shield_penalty = 30.0;
  }
  in.progress = !a.has("quiet");
  RenderedModels models;
  if (auto e = source_option(a, in.env, models, in.make_source); !e.empty()) return fail(e);
  // The flags of the file this run writes (and of a --init-model it starts from).
  const std::uint32_t flags = NavEnv::policy_flags(in.env) |
                              (in.validate_with_shield ? control::kPolicyFlagActionShield : 0U);
  // --init-model: warm start from a policy file whose state and flags match this run's.
  control::Policy init_policy;
  static std::array<std::uint8_t, control::kPolicyFileBytes + 1> init_buf{};
  if (a.has("init-model")) {
    const std::string m = a.get("init-model");
    if (in.trainer.dueling) return fail("--init-model needs a plain (not dueling) net");
    if (const auto st = init_policy.load_file(m.c_str(), init_buf);
        st != control::PolicyStatus::kOk)
      return fail(m + ": " + control::to_string(st));
    if (const auto cs = init_policy.check_compatible(in.env.state, in.env.actions, flags);
        cs != control::PolicyStatus::kOk)
      return fail(m + ": " + control::to_string(cs));
    in.init = &init_policy.weights();
  }
  const std::string report = a.get("report", "train_report.json");
  const std::filesystem::path out_dir = std::filesystem::path(report).parent_path();
  const std::string stem = std::filesystem::path(report).stem().string();
  const control::PolicyMeta meta = control::make_policy_meta(in.env.state, in.env.actions, flags);
  // --snapshot-every N: <report stem>_epNNNNN.pxpl beside the report every N episodes.
  std::string snapshot_error;
  if (a.has("snapshot-every")) {
    in.snapshot_every = std::stoi(a.get("snapshot-every"));
    if (in.snapshot_every <= 0) return fail("--snapshot-every must be > 0");
    in.on_snapshot = [&](int episode, const control::PolicyWeights& w) {
      char name[32];
      std::snprintf(name, sizeof name, "_ep%05d.pxpl", episode);
      const std::string path = (out_dir / (stem + name)).string();
      if (auto e = write_policy_file(path, w, meta); !e.empty() && snapshot_error.empty())
        snapshot_error = path + ": " + e;
    };
  }
  const TrainResult r = train(in);
  if (!snapshot_error.empty()) return fail("snapshot not written: " + snapshot_error);
  json j{{"world", world},
         {"recipe", recipe},
         {"seed", in.seed},
         {"episodes", in.trainer.episodes},
         {"observation", a.get("observation", "analytic")},
         {"init_model", a.get("init-model", "")},
         {"epsilon_start", in.trainer.epsilon_start},
         {"first_success_episode", r.first_success_episode},
         {"episodes_to_90pct", r.episodes_to_90pct},
         {"success_window", in.trainer.success_window},
         {"wall_s", r.wall_s},
         {"env_steps", r.env_steps},
         {"env_steps_per_s", r.env_steps_per_s},
         {"final_loss", r.final_loss},
         {"best_episode", r.best_episode},
         {"best_reason", r.best_reason},
         {"env",
          {{"max_steps", in.env.max_steps},
           {"use_memory", in.env.use_memory},
           {"memory_horizon_s", in.env.memory.horizon_s},
           {"memory_stereo_baseline_m", in.env.memory.stereo_baseline_m},
           {"half_occlusion", in.env.obs.half_occlusion},
           {"proximity_gain", in.env.shaping.proximity_gain},
           {"proximity_range_m", in.env.shaping.proximity_range_m},
           {"heading_gain", in.env.reward.heading_gain},
           {"max_range_m", in.env.state.max_range_m},
           {"use_shield", in.env.use_shield},
           {"shield_horizon_s", in.env.shield.horizon_s},
           {"shield_margin_m", in.env.shield.margin_m},
           {"shield_speed_levels", in.env.shield.speed_levels},
           {"shield_memory_horizon_s", in.env.shield.memory_horizon_s},
           {"shield_memory_keep_within_m", in.env.shield.memory_keep_within_m},
           {"shield_memory_body_depth_m", in.env.shield.memory_body_depth_m},
           {"shield_turn_in_place", in.env.shield.turn_in_place_when_blocked},
           {"shield_keep_turn", in.env.shield.keep_turn_direction_when_blocked},
           {"shield_avoid_unseen", in.env.shield.avoid_unseen},
           {"validate_with_shield", in.validate_with_shield}}},
         {"learner",
          {{"double_dqn", in.trainer.double_dqn},
           {"huber", in.trainer.huber},
           {"dueling", in.trainer.dueling},
           {"n_step", in.trainer.n_step},
           {"shield_penalty", in.trainer.shield_penalty}}},
         {"episode_rewards", r.episode_rewards},
         {"episode_outcomes", r.episode_outcomes}};
  int succ = 0;
  for (int o : r.episode_outcomes)
    succ += o == 2;
  j["overall_success_rate"] = r.episode_outcomes.empty()
                                  ? 0.0
                                  : double(succ) / static_cast<double>(r.episode_outcomes.size());
  // The best policy: file, reward plot, greedy path on the first training world.
  const std::string model = a.get("model", (out_dir / (stem + ".pxpl")).string());
  if (auto e = write_policy_file(model, r.best, meta); !e.empty()) return fail(e);
  j["model"] = model;
  const std::string reward_png = (out_dir / (stem + "_reward.png")).string();
  if (auto e = write_reward_plot(r.episode_rewards, 50, world + ": reward per episode", reward_png);
      !e.empty())
    return fail(e);
  control::Policy p;
  p.set(r.best, meta);
  DqnController c(p);
  NavEnv env(in.worlds[0], in.env, 4242);
  const EpisodeRecord rec = run_episode(env, c, true);
  const std::string path_png = (out_dir / (stem + "_path.png")).string();
  if (auto e = write_path_map(in.worlds[0], rec.trajectory_m, in.worlds[0].name + ": learned path",
                              path_png);
      !e.empty())
    return fail(e);
  j["greedy_run"] = {{"outcome", rec.outcome == control::StepOutcome::kGoal ? "goal" : "fail"},
                     {"steps", rec.steps},
                     {"path_m", rec.path_m}};
  j["plots"] = {reward_png, path_png};
  std::ofstream(report) << j.dump(1) << "\n";
  std::fprintf(
      stderr, "[train] done: first success %d, episodes to 90%% %d, %.1f s, %.0f steps/s → %s\n",
      r.first_success_episode, r.episodes_to_90pct, r.wall_s, r.env_steps_per_s, report.c_str());
  return 0;
}

// Diagnostics (--trace K): the last K decisions of every failed DQN episode: pose, action,
// shield mask, state sectors, and the true clearance to the nearest obstacle.
int trace_failures(const std::vector<sim::World>& worlds, const control::Policy& policy,
                   const EnvConfig& cfg, const Args& a, const SourceFactory& make_source) {
  const int k = std::stoi(a.get("trace"));
  const std::uint64_t seed = std::stoull(a.get("seed", "99"));
  for (std::size_t w = 0; w < worlds.size(); ++w) {
    NavEnv env(worlds[w], cfg, seed + w, make_source ? make_source() : nullptr);
    env.reset();
    std::vector<std::string> lines;
    while (!env.done()) {
      const control::QValues q = policy.q_values(env.state());
      const control::ShieldResult sh = env.shield(q);
      const control::ActionChoice choice = control::choose_action(
          q, cfg.use_shield ? &sh : nullptr, env.heading_error_rad(), cfg.actions);
      const std::size_t act = choice.action;
      char b[560];
      const auto& p = env.pose();
      const auto& st = env.state();
      const auto fp =
          sim::robot_level_footprints(env.world(), env.time_s(), {}, sim::Movers::kInclude);
      const sim::Clearance clr =
          sim::clearance_among(fp, env.world().size_x_m, env.world().size_y_m, {p.x_m, p.y_m},
                               cfg.robot.chassis.footprint_radius_m);
      const double cl = clr.distance_m;
      const double nb = control::wrap_angle_rad(
          std::atan2(clr.nearest_m.y() - p.y_m, clr.nearest_m.x() - p.x_m) - p.yaw_rad);
      // The shield memory's nearest point to the centre (range, bearing): what the shield knew.
      std::pair<double, double> near{std::numeric_limits<double>::infinity(), 0.0};
      for (std::size_t i = 0; i < env.shield_memory().size(); ++i) {
        const control::MemoryPoint& mp = env.shield_memory().point(i);
        const double r = std::hypot(mp.x_m - p.x_m, mp.y_m - p.y_m);
        if (r < near.first) {
          near = {r,
                  control::wrap_angle_rad(std::atan2(mp.y_m - p.y_m, mp.x_m - p.x_m) - p.yaw_rad)};
        }
      }
      std::snprintf(b, sizeof b,
                    "t=%4.1f x=%.2f y=%.2f yaw=%+.2f v=%.2f | sec %.2f %.2f %.2f %.2f %.2f g=%.2f "
                    "h=%+.2f | a=%zu mask=%d%d%d%d%d safe=%d | clear=%.3f obst=%d@%+.0fdeg mem=%zu "
                    "shield mem=%zu nearest %.2f m@%+.0fdeg",
                    env.time_s(), p.x_m, p.y_m, p.yaw_rad, env.velocity().v_m_s, st[0] * 5,
                    st[1] * 5, st[2] * 5, st[3] * 5, st[4] * 5, st[5] * 10, st[6] * 3.14159, act,
                    sh.allowed[0], sh.allowed[1], sh.allowed[2], sh.allowed[3], sh.allowed[4],
                    sh.any_safe, cl, clr.obstacle_id, nb * 57.2958, env.memory().size(),
                    env.shield_memory().size(), near.first, near.second * 57.2958);
      lines.emplace_back(b);
      env.step_velocity(choice.velocity);
    }
    const auto oc = env.stats().outcome;
    if (oc == control::StepOutcome::kGoal) continue;
    std::printf("== %s: %s after %d steps\n", worlds[w].name.c_str(),
                oc == control::StepOutcome::kCollision ? "COLLISION" : "timeout",
                env.stats().steps);
    for (std::size_t i = lines.size() > static_cast<std::size_t>(k) ? lines.size() - k : 0;
         i < lines.size(); ++i)
      std::printf("  %s\n", lines[i].c_str());
  }
  return 0;
}

// --gap: the source's camera sectors against exact geometry along the controller's paths
// (tools/dqn/observation_gap.hpp).
int gap_report(const std::vector<sim::World>& worlds, Controller& c, const EnvConfig& cfg,
               const Args& a, const SourceFactory& make_source, const std::string& obs) {
  const ObservationGap g =
      measure_gap(worlds, c, cfg, std::stoull(a.get("seed", "99")), make_source);
  json buckets = json::array();
  for (const GapBucket& b : g.buckets) {
    buckets.push_back({{"true_from_m", b.lo_m},
                       {"true_to_m", b.hi_m},
                       {"readings", b.readings},
                       {"missed", b.missed},
                       {"phantom", b.phantom},
                       {"readings_by_sector", b.readings_by_sector},
                       {"missed_by_sector", b.missed_by_sector},
                       {"rel_err_median", b.rel_err_median},
                       {"rel_err_mean", b.rel_err_mean},
                       {"abs_rel_err_p95", b.rel_err_p95}});
    std::printf(
        "true %.2f-%.2f m: %ld readings, missed %.1f%%, phantom %.1f%%, rel. error median "
        "%+.3f mean %+.3f |p95| %.3f\n",
        b.lo_m, b.hi_m, b.readings,
        100.0 * static_cast<double>(b.missed) / static_cast<double>(std::max(1L, b.readings)),
        100.0 * static_cast<double>(b.phantom) / static_cast<double>(std::max(1L, b.readings)),
        b.rel_err_median, b.rel_err_mean, b.rel_err_p95);
  }
  json j{{"worlds", a.get("worlds", "random:1-100")},
         {"observation", obs},
         {"depth_mode", a.get("depth-mode", "fused")},
         {"controller", c.name()},
         {"steps", g.steps},
         {"buckets", buckets}};
  std::ofstream(a.get("report", "gap_report.json")) << j.dump(1) << "\n";
  return 0;
}

int eval_cmd(const Args& a) {
  std::string err;
  const auto worlds = worlds_from_spec(a.get("worlds", "random:1-100"), err);
  if (worlds.empty()) return fail(err);
  EnvConfig cfg;
  if (auto e = env_options(a, cfg, "deployed"); !e.empty()) return fail(e);
  if (!a.has("max-steps")) cfg.max_steps = kEvalMaxSteps;
  cfg.dynamic = a.has("dynamic");
  const std::string ctl = a.get("controller", "dqn");
  control::Policy policy;
  static std::array<std::uint8_t, control::kPolicyFileBytes + 1> buf{};
  std::unique_ptr<Controller> c;
  if (ctl == "dqn") {
    const std::string m = a.get("model", "models/policy_dqn.pxpl");
    const auto st = policy.load_file(m.c_str(), buf);
    if (st != control::PolicyStatus::kOk) return fail(m + ": " + control::to_string(st));
    // The file says how it must be run (memory, shield); an explicit option that
    // contradicts it is refused below.
    if (!a.has("no-memory") && !a.has("memory"))
      cfg.use_memory = policy.meta().uses_sector_memory();
    if (!a.has("shield") && !a.has("no-shield"))
      cfg.use_shield = policy.meta().uses_action_shield();
    const auto cs = policy.check_compatible(cfg.state, cfg.actions, NavEnv::policy_flags(cfg));
    if (cs != control::PolicyStatus::kOk)
      return fail(
          m + ": " + control::to_string(cs) +
          (cs == control::PolicyStatus::kStateSourceMismatch
               ? (policy.meta().uses_sector_memory() ? " (the file was trained with the memory)"
                                                     : " (the file was trained without the memory)")
           : cs == control::PolicyStatus::kShieldMismatch
               ? (policy.meta().uses_action_shield() ? " (the file was trained with the shield)"
                                                     : " (the file was trained without the shield)")
               : ""));
    c = std::make_unique<DqnController>(policy);
  } else if (ctl == "apf") {
    ApfConfig ac;
    if (a.has("apf-attract")) ac.attract_gain = std::stod(a.get("apf-attract"));
    if (a.has("apf-repulse")) ac.repulse_gain = std::stod(a.get("apf-repulse"));
    if (a.has("apf-influence")) ac.influence_m = std::stod(a.get("apf-influence"));
    if (a.has("apf-turn")) ac.turn_gain = std::stod(a.get("apf-turn"));
    if (a.has("apf-slow")) ac.slow_range_m = std::stod(a.get("apf-slow"));
    c = std::make_unique<ApfController>(ac);
  } else if (ctl == "dwa") {
    DwaConfig dc;
    if (a.has("dwa-heading")) dc.heading_weight = std::stod(a.get("dwa-heading"));
    if (a.has("dwa-clear")) dc.clearance_weight = std::stod(a.get("dwa-clear"));
    if (a.has("dwa-speed")) dc.speed_weight = std::stod(a.get("dwa-speed"));
    if (a.has("dwa-cap")) dc.clearance_cap_m = std::stod(a.get("dwa-cap"));
    if (a.has("dwa-horizon")) dc.horizon_s = std::stod(a.get("dwa-horizon"));
    c = std::make_unique<DwaController>(dc);
  } else {
    return fail("unknown controller " + ctl);
  }
  RenderedModels models;
  SourceFactory make_source;
  const std::string obs = a.get("observation", "analytic");
  if (auto e = source_option(a, cfg, models, make_source); !e.empty()) return fail(e);
  if (a.has("trace") && ctl == "dqn") return trace_failures(worlds, policy, cfg, a, make_source);
  if (a.has("gap")) return gap_report(worlds, *c, cfg, a, make_source, obs);
  const bool maps = a.has("maps");
  const EvalSummary s =
      evaluate(worlds, *c, cfg, std::stoull(a.get("seed", "99")), maps, make_source);
  json j = summary_json(s);
  j["controller"] = ctl;
  j["worlds"] = a.get("worlds", "random:1-100");
  j["dynamic"] = cfg.dynamic;
  j["observation"] = obs;
  if (obs == "rendered") j["depth_mode"] = a.get("depth-mode", "fused");
  j["max_steps"] = cfg.max_steps;
  j["use_memory"] = cfg.use_memory;
  j["memory"] = {{"horizon_s", cfg.memory.horizon_s},
                 {"keep_within_m", cfg.memory.keep_within_m},
                 {"stereo_baseline_m", cfg.memory.stereo_baseline_m}};
  if (obs == "analytic") j["half_occlusion"] = cfg.obs.half_occlusion;
  j["use_shield"] = cfg.use_shield;
  if (cfg.use_shield)
    j["shield"] = {
        {"margin_m", cfg.shield.margin_m},
        {"horizon_s", cfg.shield.horizon_s},
        {"memory_horizon_s", cfg.shield.memory_horizon_s},
        {"memory_keep_within_m", cfg.shield.memory_keep_within_m},
        {"memory_body_depth_m", cfg.shield.memory_body_depth_m},
        {"turn_in_place_when_blocked", cfg.shield.turn_in_place_when_blocked},
        {"keep_turn_direction_when_blocked", cfg.shield.keep_turn_direction_when_blocked},
        {"avoid_unseen", cfg.shield.avoid_unseen},
        {"unseen_exempt_m", cfg.shield.unseen_exempt_m}};
  if (maps) {
    const std::string dir = a.get("maps");
    std::filesystem::create_directories(dir);
    for (std::size_t i = 0; i < std::min<std::size_t>(s.runs.size(), 12); ++i)
      write_path_map(worlds[i], s.runs[i].trajectory_m, ctl + " on " + worlds[i].name,
                     dir + "/" + ctl + "_" + std::to_string(i) + ".png");
  }
  std::ofstream(a.get("report", "eval_report.json")) << j.dump(1) << "\n";
  std::printf(
      "%s on %s%s (%s): success %.1f%%, collision %.1f%%, timeout %.1f%%, path ratio %.3f, "
      "min clearance %.3f m, time to goal %.1f s\n",
      ctl.c_str(), a.get("worlds").c_str(), cfg.dynamic ? " (dynamic)" : "", obs.c_str(),
      100 * s.success_rate, 100 * s.collision_rate, 100 * s.timeout_rate, s.path_ratio_median,
      s.min_clearance_m_median, s.time_to_goal_s_median);
  return 0;
}

// Golden data for the firmware's aarch64 test: a libtorch net's file image, 1000 states
// and libtorch's Q-values, as a C++ include.
int golden_cmd(const Args& a) {
  torch::manual_seed(2024);
  at::set_num_threads(1);
  QNet net(32, false);
  const control::PolicyMeta meta = control::make_policy_meta({}, {});
  std::array<std::uint8_t, control::kPolicyFileBytes> img{};
  control::serialize_policy(to_policy_weights(net), meta, img);
  const torch::Tensor s = torch::rand({1000, 7});
  s.select(1, 6).mul_(2).sub_(1);
  const torch::Tensor q = net->forward(s).detach().contiguous();
  std::ofstream o(a.get("out", "policy_torch_golden.inc"));
  o << "// Generated by `parallax-dqn torch-golden`: libtorch 7-32-32-5 net (seed 2024) as a\n"
       "// .pxpl image, 1000 states and libtorch's Q-values. Do not edit.\n";
  o << "inline constexpr std::uint8_t kGoldenPolicy[] = {";
  for (std::size_t i = 0; i < img.size(); ++i)
    o << (i % 24 == 0 ? "\n" : "") << int(img[i]) << ",";
  o << "};\ninline constexpr float kGoldenStates[1000][7] = {";
  o.precision(9);
  const float* ps = s.data_ptr<float>();
  for (int i = 0; i < 7000; ++i)
    o << (i % 7 == 0 ? "\n{" : "") << ps[i] << "F" << (i % 7 == 6 ? "}," : ",");
  o << "};\ninline constexpr float kGoldenQ[1000][5] = {";
  const float* pq = q.data_ptr<float>();
  for (int i = 0; i < 5000; ++i)
    o << (i % 5 == 0 ? "\n{" : "") << pq[i] << "F" << (i % 5 == 4 ? "}," : ",");
  o << "};\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: parallax-dqn train-dqn --world W --seed S --episodes N --report F.json\n"
        "        [--recipe teach|paper (default teach: Double, Huber, n-step 3, gains 1/1,\n"
        "         the shield teaching; paper: MSE, the paper's reward, no shield, 1-step)\n"
        "        --envs K --threads T --[no-]double --[no-]huber --dueling --nstep N\n"
        "        --validate SPEC --validate-shield --shield --no-shield --no-memory\n"
        "        --memory-horizon S --eps-start E\n"
        "        --snapshot-every N (checkpoints <report stem>_epNNNNN.pxpl)\n"
        "        --shield-penalty R (with --shield: forbidden proposals stored at reward -R)\n"
        "        --init-model M --observation analytic|rendered --models DIR]\n"
        "       parallax-dqn eval-policy --model M --worlds random:A-B [--dynamic] "
        "[--controller dqn|apf|dwa] --report F.json [--maps DIR] [--trace K] [--gap]\n"
        "        [--observation analytic|rendered --models DIR --depth-mode fused|objects]\n"
        "        [--shield-config deployed|bare (the firmware's shield, eval-policy's default;\n"
        "         or every option off, train-dqn's default)\n"
        "         --shield-margin M --shield-horizon S --shield-memory S --shield-memory-keep M\n"
        "         --shield-memory-body M --[no-]shield-turn-in-place --[no-]shield-keep-turn\n"
        "         --[no-]shield-unseen --shield-unseen-exempt M]\n"
        "        [--half-occlusion: analytic model of stereo's left-border half-occlusion]\n"
        "        [--max-steps N: episode length in 0.1 s decisions; default 300 (train-dqn),\n"
        "         600 = the soak's 60 s mission (eval-policy)]\n"
        "       parallax-dqn torch-golden --out FILE.inc\n");
    return 2;
  }
  const std::string cmd = argv[1];
  const Args a = parse(argc, argv, 2);
  try {
    if (cmd == "train-dqn") return train_cmd(a);
    if (cmd == "eval-policy") return eval_cmd(a);
    if (cmd == "torch-golden") return golden_cmd(a);
  } catch (const std::invalid_argument&) {
    return fail("--" + a.last_key + " '" + a.get(a.last_key) + "' is not a number");
  } catch (const std::out_of_range&) {
    return fail("--" + a.last_key + " '" + a.get(a.last_key) + "' is out of range");
  }
  return fail("unknown command " + cmd);
}
