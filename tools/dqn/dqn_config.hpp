// Every constant of the DQN environment and trainer, in one place. Paper values
// (Nguyen et al., §2–3) are marked "paper"; the others are our documented choices.
#pragma once

#include <cstdint>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/action_shield.hpp"
#include "firmware/control/actions.hpp"
#include "firmware/control/diff_drive_kinematics.hpp"
#include "firmware/control/reward.hpp"
#include "firmware/control/sector_memory.hpp"
#include "firmware/control/state_builder.hpp"

namespace parallax::dqn {

// Analytic observation: what the camera + detector + stereo depth would report, computed
// from ground-truth geometry (see observation.hpp).
struct AnalyticObsConfig {
  bool include_walls = true;         // walls as dense stereo columns (fused mode)
  double disparity_noise_px = 0.25;  // σ of disparity → σ_Z = Z²·σ_d/(fx·B) (stereo model)
  double dropout = 0.05;             // probability an obstacle is missed in a frame
  double wall_dropout = 0.0;         // probability a sector's wall reading is missed
  // Stereo's left-border half-occlusion: the left image is the reference, and a point at
  // depth Z in columns u < fx·T/Z has no match in the right image, so it is not measured
  // (eval-policy --gap: nearly every miss below 1 m was in sector 0). On: each detection's
  // span starts at fx·T/Z (its nearest depth), a wall sector whose columns all lie left of
  // fx·T/Z reads nothing.
  bool half_occlusion = false;
  // The occupancy grid's dense band (ObservationSource::readings()): off = only the
  // detections' box readings are filled, and observe() costs what it did. On: per band
  // column (perception::BandConfig's scale, range and disparity limits, and the near band
  // of near_band_config()) a ray through the column against the robot-level footprints and
  // (with include_walls) the arena walls, the nearest depth with the stereo noise above;
  // 0 where the firmware's band would see nothing. The sectors are the same either way
  // (the band draws its noise from a stream of its own).
  bool band_readings = false;
  double band_dropout = 0.0;  // probability a band column misses its obstacle (reads 0)
};

// Reward shaping added to the paper's step reward (a documented deviation, README.md):
// a proximity penalty −proximity_gain·clamp((proximity_range_m − d)/(proximity_range_m −
// footprint), 0, 1) with d the nearest state sector (robot-centre range with the memory),
// applied on running steps only.
struct ShapingConfig {
  double proximity_gain = 0.0;
  double proximity_range_m = 0.5;
};

struct EnvConfig {
  control::StateConfig state{};     // firmware defaults: 0.2 / 5 / 10 m
  control::RewardConfig reward{};   // paper: −100 collision, +300 goal, 2^(d/D) gate
  control::ActionConfig actions{};  // paper: ω ∈ {±1.5, ±0.75, 0}; v = v_base·h
  config::RobotParams robot = config::kDefaultRobot;
  AnalyticObsConfig obs{};
  // Ego-centric sector memory (firmware/control/sector_memory.hpp): the state's 5 sectors
  // are the memory's virtual sectors (±100°) instead of the camera's. Camera geometry and
  // max range are filled from robot/state by NavEnv. Off = the paper's memoryless state.
  bool use_memory = true;
  control::SectorMemoryConfig memory{};
  // The rolling occupancy grid (firmware/mapping/local_map.hpp) as the state's sector
  // source instead (excludes use_memory; the shield then rolls out against the grid), fed
  // with the observation's depth readings; with use_subgoal the state's goal distance and
  // heading are the grid planner's subgoal's when the straight way is blocked. The camera
  // and footprint are filled from robot by NavEnv.
  bool use_grid = false;
  bool use_subgoal = false;
  // The shield's margin on the grid (replaces shield.margin_m when use_grid).
  double grid_margin_m = control::grid_shield_config().margin_m;
  double grid_margin_per_speed_s = control::grid_shield_config().margin_per_speed_s;
  // With use_grid: track the people (mapping::LocalMapConfig::track_people): walkers out of
  // the grid, into the sectors from their tracks, and the shield tests the forecast people
  // at each rollout sample's time. The analytic camera labels walkers as people.
  bool track_people = false;
  // With track_people: the walk memory's stretches in the shield's people forecast
  // (mapping::LocalMapConfig::remember_walks; parallax-fw --walks).
  bool remember_walks = false;
  // With track_people: the motion state (control::kMotionStateSize inputs, kPolicyFlagMotion):
  // the tracked people's closing speed per sector after the paper's seven values.
  bool motion_state = false;
  // With use_grid: the person stop's distance on the grid (ShieldConfig::
  // person_stop_distance_m after on_grid(), which turns it off; 0 keeps it off). For
  // measuring the rule there; the firmware's grid shield does not run it.
  double grid_person_stop_m = 0.0;
  ShapingConfig shaping{};
  // Action shield (firmware/control/action_shield.hpp) over the memory's points: the
  // policy (training and evaluation) may only take the actions it allows. Needs use_memory.
  // Footprint radius filled from robot by NavEnv.
  bool use_shield = false;
  control::ShieldConfig shield{};
  int max_steps = 300;           // paper: 300 steps per episode
  int control_substeps = 10;     // 100 Hz control ramp inside a 0.1 s decision
  int collision_chords = 2;      // straight sweeps per decision (arc error < 0.3 mm)
  bool dynamic = false;          // walking persons move (eval); static otherwise
  bool track_clearance = false;  // min clearance per episode (eval; costs time)
};

// eval-policy's episode length (decisions of 0.1 s): the 60 s mission budget of the
// host-in-the-loop soak (parallax-soak --timeout-s), not the paper's 300-step training episode.
// With the deployed shield a robot slowed near obstacles is often still on its way at 30 s
// (docs/experiments/dqn-2026-12.md, "The deployed shield"); --max-steps 300 measures that.
inline constexpr int kEvalMaxSteps = 600;

struct TrainerConfig {
  int episodes = 1500;           // paper
  int hidden = 32;               // paper: 7 → 32 → 32 → 5
  double learning_rate = 1e-3;   // Adam (paper: Adam; rate ours)
  double gamma = 0.99;           // ours (TurtleBot3 DQN value)
  int batch_size = 64;           // ours
  int replay_capacity = 100000;  // ours
  int target_sync_steps = 500;   // hard copy of the policy net every N optimiser steps
  double epsilon_start = 1.0;    // ε-greedy, linear in env steps, then constant
  double epsilon_end = 0.05;
  int epsilon_decay_steps = 15000;  // ≈ the first 60–100 episodes
  int success_window = 100;         // rolling success for "episodes to 90 %"
  int reward_window = 50;           // rolling mean reward that picks the "best" policy
  int envs = 1;                     // environments stepped per tick (1 = paper)
  int threads = 1;                  // worker threads stepping them
  // Learner options (ablations): all off = the paper's DQN.
  bool double_dqn = false;
  bool huber = false;
  bool dueling = false;
  int n_step = 1;
  double grad_clip = 10.0;  // global norm clip (ours; keeps MSE on ±300 stable)
  int validate_every = 0;   // episodes; >0 with validation worlds: keep best by it
  // Learning with the shield, "the shield teaches" (ours; after Alshiekh et al., Safe
  // Reinforcement Learning via Shielding, 2018): > 0 with EnvConfig::use_shield, the agent
  // proposes unmasked (ε-greedy over all actions); a proposal the shield forbids, while some
  // action is contact-free, is replaced by the shield's choice and also stored as a terminal
  // transition with reward −shield_penalty, and the targets are unmasked. So the forbidden
  // actions' values are corrected (the masked variant never took them, and learned to head
  // where only the fallback was left). 0 = the masked variant.
  double shield_penalty = 0.0;
};

}  // namespace parallax::dqn
