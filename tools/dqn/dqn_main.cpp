// parallax-dqn: train-dqn, eval-policy, torch-golden (see tools/dqn/README.md; the options:
// parallax-dqn COMMAND --help).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>

#include "sim_hal/world/clearance.hpp"
#include "tools/cli/cli.hpp"
#include "tools/dqn/baselines.hpp"
#include "tools/dqn/evaluate.hpp"
#include "tools/dqn/observation_gap.hpp"
#include "tools/dqn/plots.hpp"
#include "tools/dqn/rendered_observation.hpp"
#include "tools/dqn/space_time_planner.hpp"
#include "tools/dqn/trainer.hpp"
#include "tools/dqn/vo_controller.hpp"

namespace {

using namespace parallax;
using namespace parallax::dqn;
using nlohmann::json;
using parallax::cli::Spec;

constexpr const char* kProgram = "parallax-dqn";

int fail(const std::string& m) {
  std::fprintf(stderr, "parallax-dqn: error: %s\n", m.c_str());
  return 1;
}

// Environment options shared by train-dqn and eval-policy (the policy needs the state it
// was trained on: memory on/off and its horizon). The fields of `env` that no preset
// touches are bound directly; the shield's single fields are applied over the preset.
struct EnvOptions {
  EnvConfig env;
  std::string shield_preset;
  std::optional<double> shield_horizon_s, shield_margin_m, shield_memory_s, shield_memory_keep_m,
      shield_memory_body_m, shield_unseen_exempt_m, shield_person_stop_m, shield_person_corridor_m,
      shield_person_moving_m_s;
  std::optional<int> shield_levels;
  bool shield_unseen = false, no_shield_unseen = false;
  bool turn_in_place = false, no_turn_in_place = false;
  bool keep_turn = false, no_keep_turn = false;
  bool stop_blocked = false, no_stop_blocked = false;
  bool only_closer = false, no_only_closer = false;
  // The observation source: analytic model, or the renderer and the firmware's own
  // perception pipeline (tools/dqn/rendered_observation.hpp).
  std::string observation = "analytic";
  std::string depth_mode = "fused";
  std::string models = "models";
};

// `shield_preset` is --shield-config's default: deployed (the firmware's shield,
// eval-policy's default: what the robot runs) or bare (ShieldConfig's defaults, every option
// off: train-dqn's default; the shipped policy was selected with it, and the deployed
// shield's 0.10 m margin leaves 300-step training episodes timing out on paper6x6).
void declare_env_options(CLI::App& app, EnvOptions& o, const char* shield_preset) {
  namespace cli = parallax::cli;
  EnvConfig& e = o.env;
  o.shield_preset = shield_preset;
  cli::flag(app, "--no-memory", e.use_memory, "state without the sector memory", false);
  cli::flag(app, "--grid", e.use_grid,
            "state's sectors from the rolling occupancy grid (replaces the sector memory; "
            "the shield rolls out against the grid)");
  cli::value(app, "--grid-margin", e.grid_margin_m,
             "with --grid: the shield's clearance beyond the footprint (also the planner's)",
             {.unit = "m", .min = 0.0});
  cli::value(app, "--grid-margin-per-speed", e.grid_margin_per_speed_s,
             "with --grid: the shield's clearance added per m/s above the floor speed",
             {.unit = "s", .min = 0.0});
  cli::value(app, "--grid-person-stop", e.grid_person_stop_m,
             "with --grid: the shield's person stop at this distance (the firmware's grid shield "
             "has none; 0: off)",
             {.unit = "m", .min = 0.0});
  cli::flag(app, "--dynamic", e.dynamic, "worlds with moving obstacles (walkers walk)");
  cli::flag(app, "--people", e.track_people,
            "with --grid: track people (out of the grid, into the sectors from their tracks; "
            "the shield tests where they will be)");
  cli::flag(app, "--walks", e.remember_walks,
            "with --people: remember the people who pace a line; the shield tests each trusted "
            "walk's stretch instead of its track, also after the tracker has let the person go "
            "(parallax-fw --walks)");
  cli::flag(app, "--motion", e.motion_state,
            "with --people: the motion state (the tracked people's closing speed per sector "
            "after the paper's seven values; a 12-input policy)");
  cli::flag(app, "--subgoal", e.use_subgoal,
            "with --grid: the state's goal is the grid planner's subgoal when the way is "
            "blocked");
  cli::value(app, "--memory-horizon", e.memory.horizon_s, "sector memory horizon",
             {.unit = "s", .min = 0.0});
  cli::value(app, "--memory-keep", e.memory.keep_within_m, "memory keeps points within",
             {.unit = "m", .min = 0.0});
  cli::value(app, "--proximity-gain", e.shaping.proximity_gain, "proximity penalty gain",
             {.min = 0.0});
  cli::value(app, "--proximity-range", e.shaping.proximity_range_m, "proximity penalty range",
             {.unit = "m", .min = 0.0});
  cli::value(app, "--heading-gain", e.reward.heading_gain, "heading reward gain", {.min = 0.0});
  cli::value(app, "--max-range", e.state.max_range_m, "sector range cap",
             {.unit = "m", .min = 0.0});
  cli::flag(app, "--shield", e.use_shield, "run with the action shield");
  cli::choice(app, "--shield-config", o.shield_preset, {"deployed", "bare"},
              "shield preset (deployed: the firmware's; bare: every option off); the options "
              "below change single fields");
  const Spec preset_s{.unit = "s", .min = 0.0, .default_text = "the preset's"};
  const Spec preset_m{.unit = "m", .min = 0.0, .default_text = "the preset's"};
  cli::value(app, "--shield-horizon", o.shield_horizon_s, "shield look-ahead", preset_s);
  cli::value(app, "--shield-margin", o.shield_margin_m, "shield margin", preset_m);
  cli::value(app, "--shield-levels", o.shield_levels, "shield speed levels",
             {.min = 1, .default_text = "the preset's"});
  cli::value(app, "--shield-memory", o.shield_memory_s, "shield memory horizon", preset_s);
  cli::value(app, "--shield-memory-keep", o.shield_memory_keep_m, "shield memory keeps within",
             preset_m);
  cli::value(app, "--shield-memory-body", o.shield_memory_body_m, "shield memory body depth",
             preset_m);
  cli::flag(app, "--shield-unseen", o.shield_unseen, "shield avoids unseen space");
  cli::flag(app, "--no-shield-unseen", o.no_shield_unseen, "shield ignores unseen space");
  cli::value(app, "--shield-unseen-exempt", o.shield_unseen_exempt_m, "unseen space exempt within",
             preset_m);
  cli::value(app, "--shield-person-stop", o.shield_person_stop_m,
             "shield stops for a person in the corridor within this distance of the front (0: "
             "off)",
             preset_m);
  cli::value(app, "--shield-person-corridor", o.shield_person_corridor_m,
             "the person stop's corridor: half-width beyond the footprint", preset_m);
  cli::value(app, "--shield-person-moving", o.shield_person_moving_m_s,
             "the person stop counts only people walking faster than this (0: every person)",
             {.unit = "m/s", .min = 0.0, .default_text = "the preset's"});
  cli::flag(app, "--shield-turn-in-place", o.turn_in_place, "turn in place when blocked");
  cli::flag(app, "--no-shield-turn-in-place", o.no_turn_in_place,
            "do not turn in place when blocked");
  cli::flag(app, "--shield-keep-turn", o.keep_turn, "keep the turn direction when blocked");
  cli::flag(app, "--no-shield-keep-turn", o.no_keep_turn,
            "do not keep the turn direction when blocked");
  cli::flag(app, "--shield-stop-when-blocked", o.stop_blocked,
            "stop (v = 0, w = 0) when nothing is free, instead of the latest contact at the floor "
            "speed");
  cli::flag(app, "--no-shield-stop-when-blocked", o.no_stop_blocked,
            "when nothing is free, drive the latest contact at the floor speed");
  cli::flag(app, "--shield-only-closer", o.only_closer,
            "a rollout sample touches only when it is also nearer than the start pose");
  cli::flag(app, "--no-shield-only-closer", o.no_only_closer,
            "every rollout sample within reach touches");
  cli::flag(app, "--half-occlusion", e.obs.half_occlusion,
            "analytic model of stereo's left-border half-occlusion");
  cli::value(app, "--max-steps", e.max_steps,
             "episode length in 0.1 s decisions (600 = the "
             "soak's 60 s mission)",
             {.min = 1});
  cli::choice(app, "--observation", o.observation, {"analytic", "rendered"},
              "observation source (rendered: renderer + the firmware's perception)");
  cli::value(app, "--models", o.models, "model directory for --observation rendered",
             {.metavar = "DIR"});
  cli::choice(app, "--depth-mode", o.depth_mode, {"fused", "objects"},
              "rendered source's depth mode");
}

// The parsed options made into `e` (the preset, then the single shield fields).
void apply_env_options(EnvOptions& o) {
  EnvConfig& e = o.env;
  if (e.use_grid) e.use_memory = false;  // one sector source
  if (o.shield_preset == "deployed") e.shield = control::deployed_shield_config();
  if (o.shield_horizon_s) e.shield.horizon_s = *o.shield_horizon_s;
  if (o.shield_margin_m) e.shield.margin_m = *o.shield_margin_m;
  if (o.shield_levels) e.shield.speed_levels = *o.shield_levels;
  if (o.shield_memory_s) e.shield.memory_horizon_s = *o.shield_memory_s;
  if (o.shield_memory_keep_m) e.shield.memory_keep_within_m = *o.shield_memory_keep_m;
  if (o.shield_memory_body_m) e.shield.memory_body_depth_m = *o.shield_memory_body_m;
  if (o.shield_unseen) e.shield.avoid_unseen = true;
  if (o.no_shield_unseen) e.shield.avoid_unseen = false;
  if (o.shield_unseen_exempt_m) e.shield.unseen_exempt_m = *o.shield_unseen_exempt_m;
  if (o.shield_person_stop_m) e.shield.person_stop_distance_m = *o.shield_person_stop_m;
  if (o.shield_person_corridor_m) e.shield.person_corridor_margin_m = *o.shield_person_corridor_m;
  if (o.shield_person_moving_m_s) e.shield.person_moving_min_m_s = *o.shield_person_moving_m_s;
  if (o.turn_in_place) e.shield.turn_in_place_when_blocked = true;
  if (o.no_turn_in_place) e.shield.turn_in_place_when_blocked = false;
  if (o.keep_turn) e.shield.keep_turn_direction_when_blocked = true;
  if (o.no_keep_turn) e.shield.keep_turn_direction_when_blocked = false;
  if (o.stop_blocked) e.shield.stop_when_blocked = true;
  if (o.no_stop_blocked) e.shield.stop_when_blocked = false;
  if (o.only_closer) e.shield.contact_only_when_closer = true;
  if (o.no_only_closer) e.shield.contact_only_when_closer = false;
  // The memory clears what the source measures: both eyes' fields with real stereo (the
  // rendered source, the firmware) or the analytic model of its half-occlusion; the left
  // eye's field with the analytic model that sees all of it.
  if (e.obs.half_occlusion || o.observation == "rendered")
    e.memory.stereo_baseline_m = e.robot.camera.baseline_m;
}

json summary_json(const EvalSummary& s) {
  json j{{"episodes", s.episodes},
         {"success_rate", s.success_rate},
         {"collision_rate", s.collision_rate},
         {"at_fault_collision_rate", s.at_fault_collision_rate},
         {"not_at_fault_collision_rate", s.not_at_fault_collision_rate},
         {"timeout_rate", s.timeout_rate},
         {"path_ratio_median", s.path_ratio_median},
         {"min_clearance_m_median", s.min_clearance_m_median},
         {"time_to_goal_s_median", s.time_to_goal_s_median}};
  json runs = json::array();
  for (const auto& r : s.runs)
    runs.push_back(
        {{"world", r.world},
         {"outcome", r.outcome == control::StepOutcome::kGoal        ? "goal"
                     : r.outcome == control::StepOutcome::kCollision ? "collision"
                                                                     : "timeout"},
         {"at_fault", r.outcome == control::StepOutcome::kCollision ? json(r.collision_at_fault)
                                                                    : json(nullptr)},
         {"steps", r.steps},
         {"path_m", r.path_m},
         {"shortest_m", r.shortest_m},
         {"min_clearance_m", r.min_clearance_m}});
  j["runs"] = runs;
  return j;
}

// --observation rendered: the factory of rendered sources. `models` must outlive it; ""
// or an error.
std::string source_option(const EnvOptions& o, const EnvConfig& cfg, RenderedModels& models,
                          SourceFactory& make_source) {
  const perception::DepthMode mode = o.depth_mode == "objects" ? perception::DepthMode::kObjectsOnly
                                                               : perception::DepthMode::kFused;
  if (o.observation == "analytic") return {};
  if (auto e = models.load(o.models); !e.empty()) return e;
  const control::StateConfig state = cfg.state;
  const bool dynamic = cfg.dynamic;
  const config::RobotParams robot = cfg.robot;
  make_source = [&models, robot, state, mode, dynamic]() {
    return std::make_unique<RenderedObservation>(models, robot, state, mode, dynamic);
  };
  return {};
}

struct TrainOptions {
  EnvOptions env;
  TrainInputs in;  // the trainer's settings are bound directly
  std::string world = "paper6x6";
  std::string validate;
  int validate_every = 50;
  // --recipe teach (default): Double DQN, Huber, n-step 3, heading gain 1 + proximity penalty 1,
  // learning with the bare shield teaching (penalty 30): the best first success and learning
  // measured on paper6x6 (docs/experiments/dqn-2026-12.md, Table 1). --recipe paper: the paper's
  // learner and reward (MSE, gain 5, no shaping, no shield, 1-step). Single options then change
  // single settings (--no-double, --no-huber, --no-shield remove).
  std::string recipe = "teach";
  bool no_shield = false, double_dqn = false, no_double = false, huber = false, no_huber = false;
  bool quiet = false;
  std::optional<int> n_step;
  std::optional<double> shield_penalty;
  std::string init_model;
  std::string report = "train_report.json";
  std::string model;
};

void declare_train_options(CLI::App& app, TrainOptions& o) {
  namespace cli = parallax::cli;
  TrainerConfig& t = o.in.trainer;
  cli::value(app, "--world", o.world, "training worlds (paper6x6 | random:A-B | clutter:A-B | ...)",
             {.metavar = "SPEC"});
  cli::value(app, "--validate", o.validate, "validation worlds: keep the best policy by them",
             {.metavar = "SPEC"});
  cli::value(app, "--validate-every", o.validate_every, "episodes between validations", {.min = 0});
  cli::flag(app, "--validate-shield", o.in.validate_with_shield,
            "learn without the shield, select (and deploy) with it");
  cli::value(app, "--seed", o.in.seed, "training seed");
  cli::value(app, "--episodes", t.episodes, "training episodes", {.min = 1});
  cli::value(app, "--envs", t.envs, "environments stepped per tick", {.min = 1});
  cli::value(app, "--threads", t.threads, "worker threads stepping them", {.min = 1});
  cli::choice(app, "--recipe", o.recipe, {"teach", "paper"},
              "teach: Double, Huber, n-step 3, gains 1/1, the shield teaching; paper: MSE, the "
              "paper's reward, no shield, 1-step");
  cli::flag(app, "--no-shield", o.no_shield, "train without the action shield");
  cli::flag(app, "--double", o.double_dqn, "Double DQN");
  cli::flag(app, "--no-double", o.no_double, "no Double DQN");
  cli::flag(app, "--huber", o.huber, "Huber loss");
  cli::flag(app, "--no-huber", o.no_huber, "MSE loss");
  cli::flag(app, "--dueling", t.dueling, "dueling net");
  cli::value(app, "--nstep", o.n_step, "n-step returns",
             {.min = 1, .default_text = "3 (teach), 1 (paper)"});
  cli::value(app, "--gamma", t.gamma, "discount", {.min = 0.0, .max = 1.0});
  cli::value(app, "--lr", t.learning_rate, "Adam learning rate", {.min = 0.0});
  cli::value(app, "--target-sync", t.target_sync_steps, "optimiser steps between target copies",
             {.min = 1});
  cli::value(app, "--eps-start", t.epsilon_start, "initial epsilon", {.min = 0.0, .max = 1.0});
  cli::value(app, "--eps-end", t.epsilon_end, "final epsilon", {.min = 0.0, .max = 1.0});
  cli::value(app, "--eps-decay-steps", t.epsilon_decay_steps, "env steps of epsilon decay",
             {.min = 0});
  cli::value(app, "--shield-penalty", o.shield_penalty,
             "with the shield: forbidden proposals stored at reward -R (> 0)",
             {.min = 0.0, .default_text = "30 (teach with the shield), else 0"});
  cli::flag(app, "--quiet", o.quiet, "no progress lines");
  cli::value(app, "--init-model", o.init_model,
             "warm start from this policy file (same state and flags; a --motion run may start "
             "from a seven-input file)",
             {.metavar = "FILE"});
  cli::value(app, "--snapshot-every", o.in.snapshot_every,
             "checkpoint <report stem>_epNNNNN.pxpl every N episodes",
             {.min = 1, .default_text = "none"});
  cli::value(app, "--report", o.report, "report (the plots and policy go beside it)",
             {.metavar = "FILE"});
  cli::value(app, "--model", o.model, "policy file written",
             {.metavar = "FILE", .default_text = "<report stem>.pxpl"});
  declare_env_options(app, o.env, "bare");
}

// The training run the parsed options describe; "" or the error.
std::string configure_train(TrainOptions& o, const CLI::App& app, RenderedModels& models) {
  TrainInputs& in = o.in;
  std::string err;
  in.worlds = worlds_from_spec(o.world, err);
  if (in.worlds.empty()) return err;
  if (!o.validate.empty()) {
    in.validation_worlds = worlds_from_spec(o.validate, err);
    if (in.validation_worlds.empty()) return err;
    in.trainer.validate_every = o.validate_every;
  }
  apply_env_options(o.env);
  in.env = o.env.env;
  const bool teach = o.recipe == "teach";
  if (teach) {
    if (!parallax::cli::given(app, "--heading-gain")) in.env.reward.heading_gain = 1.0;
    if (!parallax::cli::given(app, "--proximity-gain")) in.env.shaping.proximity_gain = 1.0;
    // The shield needs obstacles: the memory's points or the grid.
    if (in.env.use_memory || in.env.use_grid) in.env.use_shield = true;
  }
  if (o.no_shield) in.env.use_shield = false;
  in.trainer.double_dqn = (teach || o.double_dqn) && !o.no_double;
  in.trainer.huber = (teach || o.huber) && !o.no_huber;
  in.trainer.n_step = o.n_step.value_or(teach ? 3 : 1);
  if (o.shield_penalty) {
    in.trainer.shield_penalty = *o.shield_penalty;
    if (!(in.trainer.shield_penalty > 0.0) || !in.env.use_shield)
      return "--shield-penalty R needs R > 0 and the shield (--shield or --recipe teach)";
  } else if (teach && in.env.use_shield) {
    in.trainer.shield_penalty = 30.0;
  }
  in.progress = !o.quiet;
  return source_option(o.env, in.env, models, in.make_source);
}

// train-dqn's report: what ran, how it learned.
json train_report(const TrainOptions& o, const TrainResult& r) {
  const TrainInputs& in = o.in;
  json j{{"world", o.world},
         {"recipe", o.recipe},
         {"seed", in.seed},
         {"episodes", in.trainer.episodes},
         {"observation", o.env.observation},
         {"init_model", o.init_model},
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
           {"use_grid", in.env.use_grid},
           {"use_subgoal", in.env.use_subgoal},
           {"grid_margin_m", in.env.grid_margin_m},
           {"grid_margin_per_speed_s", in.env.grid_margin_per_speed_s},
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
           {"shield_stop_when_blocked", in.env.shield.stop_when_blocked},
           {"shield_contact_only_when_closer", in.env.shield.contact_only_when_closer},
           {"shield_avoid_unseen", in.env.shield.avoid_unseen},
           {"shield_person_stop_distance_m", in.env.shield.person_stop_distance_m},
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
  for (int oc : r.episode_outcomes)
    succ += oc == 2;
  j["overall_success_rate"] = r.episode_outcomes.empty()
                                  ? 0.0
                                  : double(succ) / static_cast<double>(r.episode_outcomes.size());
  return j;
}

// The best policy: file, reward plot, greedy path on the first training world; their names
// go into `j`. "" or the error.
std::string write_train_outputs(const TrainOptions& o, const TrainResult& r,
                                const control::PolicyMeta& meta, json& j) {
  const TrainInputs& in = o.in;
  const std::filesystem::path out_dir = std::filesystem::path(o.report).parent_path();
  const std::string stem = std::filesystem::path(o.report).stem().string();
  const std::string model = o.model.empty() ? (out_dir / (stem + ".pxpl")).string() : o.model;
  if (auto e = write_policy_file(model, r.best, meta); !e.empty()) return e;
  j["model"] = model;
  const std::string reward_png = (out_dir / (stem + "_reward.png")).string();
  if (auto e =
          write_reward_plot(r.episode_rewards, 50, o.world + ": reward per episode", reward_png);
      !e.empty())
    return e;
  control::Policy p;
  p.set(r.best, meta);
  DqnController c(p);
  NavEnv env(in.worlds[0], in.env, 4242);
  const EpisodeRecord rec = run_episode(env, c, true);
  const std::string path_png = (out_dir / (stem + "_path.png")).string();
  if (auto e = write_path_map(in.worlds[0], rec.trajectory_m, in.worlds[0].name + ": learned path",
                              path_png);
      !e.empty())
    return e;
  j["greedy_run"] = {{"outcome", rec.outcome == control::StepOutcome::kGoal ? "goal" : "fail"},
                     {"steps", rec.steps},
                     {"path_m", rec.path_m}};
  j["plots"] = {reward_png, path_png};
  return {};
}

int train_cmd(TrainOptions& o, const CLI::App& app) {
  RenderedModels models;
  if (auto e = configure_train(o, app, models); !e.empty()) return fail(e);
  TrainInputs& in = o.in;
  // The flags of the file this run writes (and of a --init-model it starts from).
  const std::uint32_t flags = NavEnv::policy_flags(in.env) |
                              (in.validate_with_shield ? control::kPolicyFlagActionShield : 0U);
  // --init-model: warm start from a policy file whose state and flags match this run's. A
  // motion run may start from a seven-input file of the same state otherwise: its net begins
  // as that policy, the closing speeds' weights at 0.
  control::Policy init_policy;
  static std::array<std::uint8_t, control::kPolicyMaxFileBytes + 1> init_buf{};
  if (!o.init_model.empty()) {
    const std::string& m = o.init_model;
    if (in.trainer.dueling) return fail("--init-model needs a plain (not dueling) net");
    if (const auto st = init_policy.load_file(m.c_str(), init_buf);
        st != control::PolicyStatus::kOk)
      return fail(m + ": " + control::to_string(st));
    const std::uint32_t init_flags =
        init_policy.meta().uses_motion() ? flags : flags & ~control::kPolicyFlagMotion;
    if (const auto cs = init_policy.check_compatible(in.env.state, in.env.actions, init_flags);
        cs != control::PolicyStatus::kOk)
      return fail(m + ": " + control::to_string(cs));
    in.init = &init_policy.weights();
  }
  const std::filesystem::path out_dir = std::filesystem::path(o.report).parent_path();
  const std::string stem = std::filesystem::path(o.report).stem().string();
  const control::PolicyMeta meta = control::make_policy_meta(in.env.state, in.env.actions, flags);
  // --snapshot-every N: <report stem>_epNNNNN.pxpl beside the report every N episodes.
  std::string snapshot_error;
  if (in.snapshot_every > 0) {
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
  json j = train_report(o, r);
  if (auto e = write_train_outputs(o, r, meta, j); !e.empty()) return fail(e);
  std::ofstream(o.report) << j.dump(1) << "\n";
  std::fprintf(
      stderr, "[train] done: first success %d, episodes to 90%% %d, %.1f s, %.0f steps/s → %s\n",
      r.first_success_episode, r.episodes_to_90pct, r.wall_s, r.env_steps_per_s, o.report.c_str());
  return 0;
}

struct EvalOptions {
  EnvOptions env;
  std::string worlds = "random:1-100";
  std::string controller = "dqn";
  std::string model = "models/policy_dqn.pxpl";
  bool memory = false;
  bool no_shield = false;
  ApfConfig apf;
  DwaConfig dwa;
  SpaceTimeConfig st;
  std::optional<int> trace;
  bool gap = false;
  std::string maps;
  std::uint64_t seed = 99;
  std::string report;
};

void declare_eval_options(CLI::App& app, EvalOptions& o) {
  namespace cli = parallax::cli;
  o.env.env.max_steps = kEvalMaxSteps;
  cli::value(app, "--worlds", o.worlds,
             "evaluation worlds (random:A-B | crowd:A-B | clutter:A-B | paper6x6 | ...)",
             {.metavar = "SPEC"});
  cli::choice(
      app, "--controller", o.controller,
      {"dqn", "apf", "dwa", "vo", "vo-oracle", "st", "st-walks", "st-look", "st-oracle", "st-seen",
       "st-now", "st-seen-now", "st-seen-walks", "st-seen-look"},
      "controller (vo: velocity obstacles on the grid and the tracked people; needs --grid "
      "--people; vo-oracle: the same with every walker's true future, an upper bound; "
      "st: a beam search in space and time on the grid and the tracks; st-walks: the same "
      "with the walks remembered (mapping::WalkMemory); st-look: st-walks that watches the "
      "walks from the start first; st-oracle: the "
      "same over every walker's true future; st-seen: the true future of the walkers the "
      "view held in the last --seen-for s; st-now: every walker's true position and velocity "
      "now, rolled forward at that velocity; st-seen-now: both; st-seen-walks, st-seen-look: "
      "st-walks, st-look with the walk memory fed perfect tracks of the walkers in view)");
  cli::value(app, "--model", o.model, "policy file (--controller dqn)", {.metavar = "FILE"});
  cli::flag(app, "--memory", o.memory, "with the sector memory (default: as the policy file says)");
  cli::flag(app, "--no-shield", o.no_shield,
            "without the action shield (default: as the policy file says)");
  cli::value(app, "--apf-attract", o.apf.attract_gain, "APF attraction gain", {.min = 0.0});
  cli::value(app, "--apf-repulse", o.apf.repulse_gain, "APF repulsion gain", {.min = 0.0});
  cli::value(app, "--apf-influence", o.apf.influence_m, "APF influence range",
             {.unit = "m", .min = 0.0});
  cli::value(app, "--apf-turn", o.apf.turn_gain, "APF turn gain", {.min = 0.0});
  cli::value(app, "--apf-slow", o.apf.slow_range_m, "APF slow-down range",
             {.unit = "m", .min = 0.0});
  cli::value(app, "--dwa-heading", o.dwa.heading_weight, "DWA heading weight", {.min = 0.0});
  cli::value(app, "--dwa-clear", o.dwa.clearance_weight, "DWA clearance weight", {.min = 0.0});
  cli::value(app, "--dwa-speed", o.dwa.speed_weight, "DWA speed weight", {.min = 0.0});
  cli::value(app, "--dwa-cap", o.dwa.clearance_cap_m, "DWA clearance cap",
             {.unit = "m", .min = 0.0});
  cli::value(app, "--dwa-horizon", o.dwa.horizon_s, "DWA horizon", {.unit = "s", .min = 0.0});
  cli::value(app, "--seen-for", o.st.seen_for_s,
             "st-seen, st-seen-now: a walker counts as known this long after the view held it",
             {.unit = "s", .min = 0.0});
  cli::value(app, "--trace", o.trace,
             "print the last K decisions of every failed DQN episode instead of evaluating",
             {.min = 1, .metavar = "K"});
  cli::flag(app, "--gap", o.gap,
            "measure the source's camera sectors against exact geometry instead");
  cli::value(app, "--maps", o.maps, "write path maps of the first 12 worlds here",
             {.metavar = "DIR"});
  cli::value(app, "--seed", o.seed, "evaluation seed");
  cli::value(app, "--report", o.report, "report",
             {.metavar = "FILE", .default_text = "eval_report.json, with --gap gap_report.json"});
  declare_env_options(app, o.env, "deployed");
}

// Diagnostics (--trace K): the last K decisions of every failed DQN episode: pose, action,
// shield mask, state sectors, and the true clearance to the nearest obstacle.
int trace_failures(const std::vector<sim::World>& worlds, const control::Policy& policy,
                   const EnvConfig& cfg, int k, std::uint64_t seed,
                   const SourceFactory& make_source) {
  for (std::size_t w = 0; w < worlds.size(); ++w) {
    NavEnv env(worlds[w], cfg, seed + w, make_source ? make_source() : nullptr);
    env.reset();
    std::vector<std::string> lines;
    while (!env.done()) {
      const control::QValues q = policy.q_values(env.state());
      const control::ShieldResult sh = env.shield(q);
      const control::ActionChoice choice = control::choose_action(
          q, env.shield_active() ? &sh : nullptr, env.heading_error_rad(), cfg.actions);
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
      std::string line = b;
      for (const sim::Footprint& f : fp) {
        if (f.obstacle_id != clr.obstacle_id) continue;
        char kb[64];
        std::snprintf(kb, sizeof kb, " [nearest %s]",
                      f.kind == sim::ObstacleKind::kPerson ? "person" : "static");
        line += kb;
        break;
      }
      if (env.local_map() == nullptr && env.shield_active())
        line += std::string(" | ") + control::to_string(sh.reason);
      if (const mapping::LocalMap* m = env.local_map(); m != nullptr && m->config().track_people) {
        // The tracked people (id, status, range, bearing, speed) and the shield's reason.
        line += std::string(" | ") + control::to_string(sh.reason) + " tracks";
        for (const mapping::Track& t : m->tracker().tracks()) {
          char tb[96];
          std::snprintf(
              tb, sizeof tb, " #%u%s %.2fm@%+.0fdeg %.2fm/s", t.id, t.confirmed() ? "" : "?",
              std::hypot(t.x_m() - p.x_m, t.y_m() - p.y_m),
              control::wrap_angle_rad(std::atan2(t.y_m() - p.y_m, t.x_m() - p.x_m) - p.yaw_rad) *
                  57.2958,
              std::hypot(t.vx_mps(), t.vy_mps()));
          line += tb;
        }
      }
      lines.push_back(line);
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
               const EvalOptions& o, const SourceFactory& make_source, const std::string& report) {
  const ObservationGap g = measure_gap(worlds, c, cfg, o.seed, make_source);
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
  json band = json::array();
  for (const BandGapBucket& b : g.band) {
    band.push_back({{"true_from_m", b.lo_m},
                    {"true_to_m", b.hi_m},
                    {"columns", b.columns},
                    {"cleared", b.cleared},
                    {"cleared_reading_nothing", b.nothing},
                    {"cleared_interior", b.interior},
                    {"too_near", b.too_near}});
    std::printf(
        "band columns, true %.2f-%.2f m: %ld, cleared %.2f%% (reading nothing %ld, interior %ld), "
        "too near %.2f%%\n",
        b.lo_m, b.hi_m, b.columns,
        100.0 * static_cast<double>(b.cleared) / static_cast<double>(std::max(1L, b.columns)),
        b.nothing, b.interior,
        100.0 * static_cast<double>(b.too_near) / static_cast<double>(std::max(1L, b.columns)));
  }
  json j{{"worlds", o.worlds},
         {"observation", o.env.observation},
         {"depth_mode", o.env.depth_mode},
         {"controller", c.name()},
         {"steps", g.steps},
         {"buckets", buckets},
         {"band_columns", band}};
  std::ofstream(report) << j.dump(1) << "\n";
  return 0;
}

// The controller eval-policy runs; for dqn, `policy` is loaded from --model and `cfg`'s
// memory and shield follow the file unless an option says otherwise. "" or the error.
std::string make_controller(const EvalOptions& o, const CLI::App& app, EnvConfig& cfg,
                            control::Policy& policy, std::unique_ptr<Controller>& c) {
  if (o.controller == "apf") {
    c = std::make_unique<ApfController>(o.apf);
    return {};
  }
  if (o.controller == "dwa") {
    c = std::make_unique<DwaController>(o.dwa);
    return {};
  }
  if (o.controller.starts_with("st")) {
    if (!cfg.use_grid || !cfg.track_people) return "--controller st needs --grid --people";
    const std::string& n = o.controller;
    SpaceTimeConfig st = o.st;
    const bool seen_walks = n == "st-seen-walks" || n == "st-seen-look";
    st.knowledge = n == "st"                           ? Knowledge::kTracks
                   : n == "st-walks" || n == "st-look" ? Knowledge::kWalks
                   : seen_walks                        ? Knowledge::kSeenWalks
                                                       : Knowledge::kTruth;
    st.seen_only = n.starts_with("st-seen") && !seen_walks;
    st.constant_velocity = n.ends_with("-now");
    st.look_first = n == "st-look" || n == "st-seen-look";
    c = std::make_unique<SpaceTimePlanner>(st);
    return {};
  }
  if (o.controller == "vo" || o.controller == "vo-oracle") {
    if (!cfg.use_grid || !cfg.track_people) return "--controller vo needs --grid --people";
    c = std::make_unique<VoController>(VoConfig{.oracle = o.controller == "vo-oracle"});
    return {};
  }
  static std::array<std::uint8_t, control::kPolicyMaxFileBytes + 1> buf{};
  const std::string& m = o.model;
  const auto st = policy.load_file(m.c_str(), buf);
  if (st != control::PolicyStatus::kOk) return m + ": " + control::to_string(st);
  // The file says how it must be run (memory, shield); an explicit option that
  // contradicts it is refused below.
  using parallax::cli::given;
  if (!given(app, "--no-memory") && !o.memory) cfg.use_memory = policy.meta().uses_sector_memory();
  if (!given(app, "--grid")) cfg.use_grid = policy.meta().uses_occupancy_grid();
  if (!given(app, "--subgoal")) cfg.use_subgoal = policy.meta().uses_subgoal();
  if (!given(app, "--people")) cfg.track_people = policy.meta().tracks_people();
  if (!given(app, "--motion")) cfg.motion_state = policy.meta().uses_motion();
  if (!given(app, "--shield") && !o.no_shield) cfg.use_shield = policy.meta().uses_action_shield();
  const auto cs = policy.check_compatible(cfg.state, cfg.actions, NavEnv::policy_flags(cfg));
  if (cs != control::PolicyStatus::kOk)
    return m + ": " + control::to_string(cs) +
           (cs == control::PolicyStatus::kStateSourceMismatch
                ? (policy.meta().uses_sector_memory()
                       ? " (the file was trained with the memory)"
                       : " (the file was trained without the memory)")
            : cs == control::PolicyStatus::kShieldMismatch
                ? (policy.meta().uses_action_shield()
                       ? " (the file was trained with the shield)"
                       : " (the file was trained without the shield)")
                : "");
  c = std::make_unique<DqnController>(policy);
  return {};
}

// eval-policy's report: the summary and the configuration it was measured with.
json eval_report(const EvalOptions& o, const EnvConfig& cfg, const EvalSummary& s) {
  const std::string& obs = o.env.observation;
  json j = summary_json(s);
  j["controller"] = o.controller;
  if (o.controller.starts_with("st-seen")) j["seen_for_s"] = o.st.seen_for_s;
  j["worlds"] = o.worlds;
  j["dynamic"] = cfg.dynamic;
  j["observation"] = obs;
  if (obs == "rendered") j["depth_mode"] = o.env.depth_mode;
  j["max_steps"] = cfg.max_steps;
  j["use_memory"] = cfg.use_memory;
  j["use_grid"] = cfg.use_grid;
  j["use_subgoal"] = cfg.use_subgoal;
  if (cfg.use_grid) j["grid_margin_m"] = cfg.grid_margin_m;
  if (cfg.use_grid) j["grid_margin_per_speed_s"] = cfg.grid_margin_per_speed_s;
  if (cfg.use_grid) j["track_people"] = cfg.track_people;
  if (cfg.use_grid && cfg.remember_walks) j["remember_walks"] = true;
  if (cfg.motion_state) j["motion_state"] = true;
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
        {"stop_when_blocked", cfg.shield.stop_when_blocked},
        {"contact_only_when_closer", cfg.shield.contact_only_when_closer},
        {"avoid_unseen", cfg.shield.avoid_unseen},
        {"unseen_exempt_m", cfg.shield.unseen_exempt_m},
        // On the grid, on_grid() turns it off unless --grid-person-stop sets it.
        {"person_stop_distance_m",
         cfg.use_grid ? cfg.grid_person_stop_m : cfg.shield.person_stop_distance_m}};
  return j;
}

int eval_cmd(EvalOptions& o, const CLI::App& app) {
  std::string err;
  const auto worlds = worlds_from_spec(o.worlds, err);
  if (worlds.empty()) return fail(err);
  apply_env_options(o.env);
  EnvConfig cfg = o.env.env;
  control::Policy policy;
  std::unique_ptr<Controller> c;
  if (auto e = make_controller(o, app, cfg, policy, c); !e.empty()) return fail(e);
  RenderedModels models;
  SourceFactory make_source;
  const std::string& obs = o.env.observation;
  if (auto e = source_option(o.env, cfg, models, make_source); !e.empty()) return fail(e);
  if (o.trace && o.controller == "dqn")
    return trace_failures(worlds, policy, cfg, *o.trace, o.seed, make_source);
  if (o.gap)
    return gap_report(worlds, *c, cfg, o, make_source,
                      o.report.empty() ? "gap_report.json" : o.report);
  const bool maps = !o.maps.empty();
  const EvalSummary s = evaluate(worlds, *c, cfg, o.seed, maps, make_source);
  const json j = eval_report(o, cfg, s);
  if (maps) {
    std::filesystem::create_directories(o.maps);
    for (std::size_t i = 0; i < std::min<std::size_t>(s.runs.size(), 12); ++i)
      write_path_map(s.runs[i].walked_world ? *s.runs[i].walked_world : worlds[i],
                     s.runs[i].trajectory_m, o.controller + " on " + worlds[i].name,
                     o.maps + "/" + o.controller + "_" + std::to_string(i) + ".png");
  }
  std::ofstream(o.report.empty() ? "eval_report.json" : o.report) << j.dump(1) << "\n";
  std::printf(
      "%s on %s%s (%s): success %.1f%%, collision %.1f%% (at fault %.1f%%, not %.1f%%), "
      "timeout %.1f%%, path ratio %.3f, min clearance %.3f m, time to goal %.1f s\n",
      o.controller.c_str(), o.worlds.c_str(), cfg.dynamic ? " (dynamic)" : "", obs.c_str(),
      100 * s.success_rate, 100 * s.collision_rate, 100 * s.at_fault_collision_rate,
      100 * s.not_at_fault_collision_rate, 100 * s.timeout_rate, s.path_ratio_median,
      s.min_clearance_m_median, s.time_to_goal_s_median);
  return 0;
}

// Golden data for the firmware's aarch64 test: a libtorch net's file image, 1000 states
// and libtorch's Q-values, as a C++ include.
int golden_cmd(const std::string& out) {
  torch::manual_seed(2024);
  at::set_num_threads(1);
  QNet net(32, false);
  const control::PolicyMeta meta = control::make_policy_meta({}, {});
  std::array<std::uint8_t, control::kPolicyFileBytes> img{};
  control::serialize_policy(to_policy_weights(net), meta, img);
  const torch::Tensor s = torch::rand({1000, 7});
  s.select(1, 6).mul_(2).sub_(1);
  const torch::Tensor q = net->forward(s).detach().contiguous();
  std::ofstream o(out);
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
  parallax::cli::Cli cli(kProgram, "Trains and evaluates the navigation policy.");
  TrainOptions train_o;
  EvalOptions eval_o;
  std::string golden_out = "policy_torch_golden.inc";
  CLI::App& train_app = cli.command("train-dqn",
                                    "train a policy (writes the report, the policy "
                                    "file and plots beside the report)");
  declare_train_options(train_app, train_o);
  CLI::App& eval_app = cli.command("eval-policy", "evaluate a policy or a classical baseline");
  declare_eval_options(eval_app, eval_o);
  CLI::App& golden_app = cli.command(
      "torch-golden", "golden data for the firmware's aarch64 test (libtorch net, states, Q)");
  parallax::cli::value(golden_app, "--out", golden_out, "C++ include written",
                       {.metavar = "FILE.inc"});
  cli.app().require_subcommand(1);
  if (argc < 2) {
    std::fputs(cli.app().help().c_str(), stderr);
    return 2;
  }
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  if (train_app.parsed()) return train_cmd(train_o, train_app);
  if (eval_app.parsed()) return eval_cmd(eval_o, eval_app);
  return golden_cmd(golden_out);
}
