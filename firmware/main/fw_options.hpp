// parallax-fw's command line: parsed and validated once at start-up (allocates: init only).
// Every number is checked (finite, in range); a bad value is refused with a message naming
// the option, never silently replaced.
#pragma once

#include <string>

#include "firmware/control/action_shield.hpp"
#include "hal/board.hpp"

namespace parallax::fw {

struct Options {
  hal::BoardConfig board{};
  std::string models_dir;   // default: the repository's models/ (set at build time)
  std::string detector;     // default: <models>/detector_int8.pxq8
  std::string policy;       // default: <models>/policy_dqn.pxpl
  std::string calibration;  // default: <models>/camera_sim.yaml
  double start_x_m = 0.0;
  double start_y_m = 0.0;
  double start_yaw_rad = 0.0;
  double goal_x_m = 0.0;
  double goal_y_m = 0.0;
  double goal_radius_m = 0.25;
  double duration_s = 120.0;
  // Lockstep only: how long (real time) to wait after a lost clock for a restarted
  // simulator (0: a lost clock ends the run). The supervisor stays in SAFE_STOP across it.
  double clock_reattach_s = 0.0;
  std::string report;     // --report FILE.json (empty: none)
  std::string telemetry;  // --telemetry FILE.jsonl (empty: none)
  // --can-key FILE: the WHEEL_CMD authentication key (firmware/can/SECOC.md), 16 raw
  // bytes, mode 0600; default $PARALLAX_CAN_KEY. Refused or missing: the mission is refused.
  std::string can_key;
  bool realtime = false;  // SCHED_FIFO + mlockall + affinity, threaded executive
  bool fused_depth = true;
  int memory = -1;  // -1: as the policy file says (default on), 0 off, 1 on
  // Safety supervisor's wheel-feedback timeout override (ms, -1: its default, 20 ms). Only
  // for bench runs against a simulator that is not itself real-time.
  double feedback_timeout_ms = -1.0;
  // Action shield's clearance margin (m); the defaults of this block are
  // control::deployed_shield_config(), the shield eval-policy measures too. The rendered
  // pipeline reports an object's median depth, so a person's arms and legs can be up to
  // ~0.3 m nearer than the state says, and 0.10 m did better in host-in-the-loop runs than
  // the bare shield's 0.03 m (paper6x6 reached, 0.03 m collides; docs/experiments).
  // Negative: the bare ShieldConfig's 0.03 m.
  double shield_margin_m = control::deployed_shield_config().margin_m;
  // The shield's speed governor (PerceptionConfig::shield_governor); --no-shield-governor
  // turns it off.
  bool shield_governor = true;
  // The shield's options for space the camera never saw (ShieldConfig; tools/dqn/README.md,
  // "Unseen-space shield"): unseen floor counts as contact, blocked → turn in place first,
  // points nearer than keep_m outlive the memory horizon (0 = off). On by default: on
  // unseen worlds in HIL they turned most collisions of the shield without them into goals
  // (docs/experiments/readme-history.md). --no-shield-unseen,
  // --no-shield-turn-in-place and --shield-memory-keep-m 0 turn them off.
  bool shield_unseen = control::deployed_shield_config().avoid_unseen;
  bool shield_turn_in_place = control::deployed_shield_config().turn_in_place_when_blocked;
  // ShieldConfig::keep_turn_direction_when_blocked (--no-shield-keep-turn turns it off). On
  // by default, together with shield_memory_body_m: alone it freed robots
  // stuck rocking on one spot but added collisions; with obstacle bodies in the shield's
  // memory, HIL on unseen worlds gave more goals for about as many collisions (docs/experiments).
  bool shield_keep_turn = control::deployed_shield_config().keep_turn_direction_when_blocked;
  double shield_memory_keep_m = control::deployed_shield_config().memory_keep_within_m;
  // ShieldConfig::memory_body_depth_m (--shield-memory-body-m M; 0 = off; default 0.2, the
  // best of 0.1–0.3 on the analytic observation, tools/dqn/README.md "Obstacle bodies").
  double shield_memory_body_m = control::deployed_shield_config().memory_body_depth_m;
  // Run the perception task's dense stereo bands on a helper thread (pinned to another CPU
  // in --realtime) while the task runs the detector: the same results, sooner. Only when the
  // machine has more than one CPU. --no-band-helper: everything on the task's thread.
  bool band_helper = true;
  bool quiet = false;
  // DDS (ROS 2 topics, firmware/telemetry/dds/README.md): off unless --dds is given.
  bool dds = false;
  std::string dds_config;  // Cyclone XML file; default: the shipped loopback one
  int dds_domain = -1;     // --dds-domain; -1: $ROS_DOMAIN_ID, else 0
  double dds_arena_m[4] = {0.0, 0.0, 6.0, 6.0};  // goals must lie inside x0 y0 x1 y1
};

enum class ParseResult { kOk, kHelp, kError };

// Fills `o`; on kError `error` says which option was wrong and why.
ParseResult parse_options(int argc, char** argv, Options& o, std::string& error);
const char* usage_text();

}  // namespace parallax::fw
