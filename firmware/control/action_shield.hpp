// Action shield: forbids the policy's actions whose short rollout would touch an obstacle
// (a deviation from the paper, tools/dqn/README.md). One implementation for the trainer
// (which learns with the mask), the evaluation and the firmware.
//
// Why: the paper's actions keep the robot moving (v = v_base·h, floored) and most learned policies'
// failures were late turns into an obstacle that the state had already shown
// (docs/experiments/dqn-2026-12.md, "Failure analysis"). A geometric check over the next second is
// cheap and exact for what the robot has seen, so the network only has to learn where to go, not
// the last-moment avoidance it learns badly from −100 rewards alone.
//
// It is also a speed governor (the paper's Eq. 7 speed depends on the heading only, so a
// hard turn towards the goal runs at 0.45 m/s even with an obstacle 0.3 m away: the
// failure analysis found most remaining collisions there).
//
// Per decision, for every action a with (v_a, ω_a) = action_velocity(a, γ): candidate
// speeds from v_a down to the floor v_min = min(v_a, min_speed_fraction·v_base) in
// speed_levels even steps. For each candidate speed the rollout starts at the current speed
// and ramps towards the candidate at accel_m_s2 (the firmware's ramp), turning at ω_a; it is
// sampled rollout_steps times over horizon_s and each sample is tested against the
// obstacles of a ContactProbe: the SectorMemory points (the camera sectors' readings, spread
// across each sector at its nearest depth, so they over-cover an obstacle) or the occupied
// cells of the rolling occupancy grid (mapping::shield_actions, firmware/mapping/
// grid_shield.hpp). Contact = centre distance < footprint_radius_m + margin_m ("reach"),
// plus margin_per_speed_s per m/s of the rollout's speed above the floor speed.
// The action's speed is the fastest contact-free candidate; the action is allowed when one
// exists. When no action is allowed, the single fallback is the action whose first contact
// (at v_min) comes latest (ties: higher Q, lower index), at v_min (or, with
// turn_in_place_when_blocked, first the turning actions at v = 0). The speeds do not depend
// on Q.
//
// Two options make a shield that never creeps into contact (both off in ShieldConfig's own
// defaults, the bare shield the shipped policy was selected with; deployed_shield_config()
// and grid_shield_config() turn them on):
// - contact_only_when_closer: a sample touches only when it is within reach AND nearer the
//   nearest obstacle than the start pose is. A robot already inside the reach of an obstacle
//   (a person stepped beside it) may turn in place or drive away, never closer; without it
//   every rollout touched at its first sample and only the fallback was left. The robot's
//   clearance (the nearest obstacle's distance) never decreases below the start's within
//   the rollout's samples.
// - stop_when_blocked: when nothing is free (no action, and no turn in place with
//   turn_in_place_when_blocked), ShieldResult::stopped is set and the command is (0, 0)
//   instead of the latest contact at the 0.1 m/s floor. A non-finite pose stops too.
// ShieldResult::reason says which case the decision was (clear, governed, turn in place,
// stopped, latest-contact fallback, person ahead) for the telemetry.
//
// Person stop (person_stop_distance_m > 0 and the caller's PersonSightings, the detector's
// person boxes of the last frames): a walking person (faster than person_moving_min_m_s,
// PersonSightings' motion test; a standing one is an obstacle like any other) in the
// corridor ahead (|lateral| ≤ footprint_radius_m + person_corridor_margin_m, along the
// current heading) whose nearest sighted part is within person_stop_distance_m of the
// robot's front forbids every forward motion, whatever the rollouts say: the robot stops
// (v = 0, ω = 0; ShieldResult::stopped, kPersonStopped), and once it is slower than
// person_turn_below_m_s the allowed actions are the turns at v = 0 whose rollout is
// contact-free (keep_turn_direction_when_blocked applies; kPersonTurnInPlace); with none it
// stands. Why: the governor treats a person like a post, creeping on at the floor speed
// round them, and a person who stepped into the path may step again; a robot that stands
// cannot run into them, and a circular robot turning in place sweeps nothing new. The
// corridor follows the heading, so once a turn has taken the person out of it the rollouts
// decide again.
//
// Moving obstacles (the grid's probe with a people forecast, mapping::PeopleForecast): each
// sample is also tested against the forecast people at the sample's time
// (ContactProbe::touches_moving), so an action is refused when it would meet a walker
// where the walker will be, not only where it was seen.
//
// Bounded: kActions × speed_levels (≤ kMaxSpeedLevels) × rollout_steps (≤ kMaxShieldSteps)
// probe tests (the memory's: kMemoryCapacity distance tests each; the grid's: one
// nearest_occupied_m of radius reach), no heap, no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/actions.hpp"
#include "firmware/control/odometry.hpp"
#include "firmware/control/person_sightings.hpp"
#include "firmware/control/sector_memory.hpp"
#include "firmware/control/view_memory.hpp"

namespace parallax::control {

inline constexpr int kMaxShieldSteps = 32;
inline constexpr int kMaxSpeedLevels = 8;

struct ShieldConfig {
  double horizon_s = 1.0;
  int rollout_steps = 10;  // 1..kMaxShieldSteps
  // The robot's size and acceleration: the default robot's here; a consumer fills them from
  // its robot description with with_robot(ShieldConfig, robot) (robot_configs.hpp), so a
  // robot of another size gets a shield of its size.
  double footprint_radius_m = config::kDefaultRobot.chassis.footprint_radius_m;
  double margin_m = 0.03;
  // A rollout's reach grows by this times its speed above the floor speed (the faster of
  // the current and the candidate speed; m per m/s): a fast pass keeps more room than a
  // crawl through a narrow gap, and a robot still fast keeps the room of its speed.
  // 0 keeps one reach for every speed.
  double margin_per_speed_s = 0.0;
  int speed_levels = 4;  // 1..kMaxSpeedLevels; 1 = no governor (forbid only)
  double accel_m_s2 = config::kDefaultRobot.limits.max_linear_accel_m_s2;
  // Horizon of the shield's own SectorMemory (the caller keeps one, fed with the same
  // camera sectors as the state's): longer than the state's 3 s, because an obstacle passed
  // slowly on the side expired from a 3 s memory before the robot was past it (failure
  // analysis). The policy's state memory stays as trained.
  double memory_horizon_s = 6.0;
  double memory_keep_within_m = 0.0;  // SectorMemoryConfig::keep_within_m of that memory
  double memory_body_depth_m = 0.0;   // SectorMemoryConfig::body_depth_m of that memory
  // When no action is contact-free down to the floor speed, try every turning action at
  // v = 0 (turn in place; the ramp still brakes from the current speed) before falling back
  // to the latest contact: a circular robot turning in place sweeps nothing new, so a wall
  // met head-on is turned away from instead of touched at the 0.1 m/s floor.
  bool turn_in_place_when_blocked = false;
  // With turn_in_place_when_blocked: while the robot already turns at |ω| ≥
  // keep_turn_min_rad_s, only the turning actions of that sense are allowed (when one of
  // them is contact-free). Without it a blocked robot picked the best-Q turn afresh each
  // decision, and as its heading swept past the goal the sense flipped: it rocked to and
  // fro for the rest of the mission, never facing the free floor behind it (HIL
  // random:6001, 47 s). The robot's own turn rate is the memory: no state here.
  bool keep_turn_direction_when_blocked = false;
  double keep_turn_min_rad_s = 0.2;
  // With a ViewMemory: a rollout pose also "touches" when a probe on the front of its
  // footprint (heading 0, ±30°, at footprint_radius_m) lies where no recent view saw free
  // floor — driving into space the camera never looked at counts as contact. Probes within
  // footprint_radius_m + unseen_exempt_m of the current centre are exempt: the ±35° camera
  // cannot see the floor just beside its own front, and the robot would never start.
  double unseen_exempt_m = 0.10;
  bool avoid_unseen = false;  // the consumer keeps a ViewMemory and passes it
  // A rollout sample touches only when it is within reach and nearer the nearest obstacle
  // than the start pose (see the header comment): a robot already close may turn in place or
  // drive away, never closer. Off: every sample within reach touches (the memory shield's).
  bool contact_only_when_closer = false;
  // Nothing free (no action, no turn in place where that is tried): stop, v = 0, ω = 0
  // (ShieldResult::stopped), instead of the latest contact at the floor speed.
  bool stop_when_blocked = false;
  // The person stop (see the header comment; 0 = off, the bare shield's): a walking person
  // sighted in the corridor ahead within this distance of the robot's front (m) → no forward
  // motion.
  double person_stop_distance_m = 0.0;
  // The corridor's half-width beyond the footprint (m): the box's lateral error and a
  // person's sway between two frames.
  double person_corridor_margin_m = 0.10;
  // How long a sighting counts after its frame (s; PersonSightings' hold): one frame the
  // detector missed does not release the stop.
  double person_hold_s = 0.3;
  // Only a person walking faster than this (m/s, PersonSightings' motion test) stops the
  // robot; 0: every person. A standing one is passed like any obstacle.
  double person_moving_min_m_s = 0.25;
  // The turns in place are tried only once the robot is slower than this (m/s): it stops
  // first, then turns. Turning while braking took the person out of the corridor before the
  // robot stood, and it drove on round a person pacing 0.6 m ahead (walker_step_in).
  double person_turn_below_m_s = 0.05;
};

// The shield the firmware deploys: parallax-fw's defaults, and what eval-policy uses unless
// told `--shield-config bare`. ShieldConfig's own defaults are the bare shield (every option
// below off) that the shipped policy was selected with, and train-dqn's default.
// - margin 0.10 m: the rendered pipeline reports an object's median depth, so a person's
//   limbs can be nearer than the state says (docs/experiments/readme-history.md);
// - points within 0.6 m outlive the horizon, obstacle bodies 0.2 m, unseen floor counts as
//   contact, blocked → turn in place, keeping the sense of an ongoing turn (tools/dqn/README.md,
//   "The deployed shield"; docs/experiments/dqn-2026-12.md measures each);
// - a person walking in the corridor within 0.8 m of the front stops the robot (then turns
//   in place where free). 0.8 m: a person who steps in 0.6 m ahead (the fault matrix's
//   walker_step_in) is seen a frame later (0.1 s, 0.05 m at 0.5 m/s) by a box whose median
//   depth lay 0.15 m beyond their nearest limb there; braking from 0.5 m/s takes 0.125 m
//   (measured there: stopped on the first frame after the step-in, standing 0.45 m off).
// - never creeps into contact (contact_only_when_closer, stop_when_blocked): a robot that
//   found itself within the margin of a remembered obstacle (one seen late, beside it while
//   it turned) had every rollout touch at its first sample, turning in place included, and
//   the latest-contact fallback then drove 0.1 m/s at a full-rate turn, decision after
//   decision, until it touched (docs/experiments/realtime-collisions-fallback.md). Now it
//   turns in place or drives away without coming nearer, or, with nothing free, stands.
constexpr ShieldConfig deployed_shield_config() {
  ShieldConfig c;
  c.margin_m = 0.10;
  c.memory_keep_within_m = 0.6;
  c.memory_body_depth_m = 0.2;
  c.avoid_unseen = true;
  c.turn_in_place_when_blocked = true;
  c.keep_turn_direction_when_blocked = true;
  c.person_stop_distance_m = 0.8;
  c.contact_only_when_closer = true;
  c.stop_when_blocked = true;
  return c;
}

// A shield config made fit for the rolling occupancy grid: the two options that keep it
// from ever creeping into contact (contact_only_when_closer, stop_when_blocked) and the
// grid's margins. The one place both consumers (parallax-fw, the DQN tool's environment) turn
// a preset into the grid's shield, so they cannot drift apart. The person stop is off there:
// the grid shield stands already when nothing is free (stop_when_blocked) and, with tracked
// people, tests where they will be (mapping::PeopleForecast).
constexpr ShieldConfig on_grid(ShieldConfig c, double margin_m, double margin_per_speed_s) {
  c.contact_only_when_closer = true;
  c.stop_when_blocked = true;
  c.person_stop_distance_m = 0.0;
  c.margin_m = margin_m;
  c.margin_per_speed_s = margin_per_speed_s;
  return c;
}

// The shield on the rolling occupancy grid: the deployed shield on the grid.
// The grid's obstacles are remembered outside the view, so the memory_* fields do not apply.
// Margin 0.04 m at the floor speed: it must cover a cell centre's offset from the surface it
// holds (up to res·√2/2 = 0.035 m at 5 cm), and a 0.4 m robot must still fit the clutter
// courses' narrowest 0.5 m gaps (0.05 m a side closes them: the robot turned to and fro at
// their mouths). Faster rollouts keep 0.1 m more per m/s above the floor (0.035 m more at
// 0.45 m/s): the collisions left at 0.04 m were fast passes beside a post's unseen side. The
// grid planner inflates by the floor's margin, so each gap it plans through is one the
// shield lets the robot crawl through (the margins measured against each other:
// docs/occupancy-grid.md, "Margins").
constexpr ShieldConfig grid_shield_config() {
  return on_grid(deployed_shield_config(), 0.04, 0.1);
}

// Why the shield allowed what it allowed, for the telemetry.
enum class ShieldReason : std::uint8_t {
  kClear,              // every action allowed at its own speed: the shield changed nothing
  kGoverned,           // some action forbidden or slowed; at least one is contact-free
  kTurnInPlace,        // nothing contact-free moving: the allowed actions turn at v = 0
  kStoppedBlocked,     // nothing free, not even a turn in place: stopped (stop_when_blocked)
  kStoppedBadPose,     // the pose was not finite: stopped (stop_when_blocked)
  kLatestContact,      // nothing free: the latest contact at the floor speed (the old fallback)
  kPersonTurnInPlace,  // a person in the corridor within the stop distance: turns at v = 0
  kPersonStopped,      // a person in the corridor within the stop distance, no turn free: stopped
};
inline constexpr std::size_t kShieldReasonCount = 8;
const char* to_string(ShieldReason r);

struct ShieldResult {
  std::array<bool, kActions> allowed{};      // the actions the policy may take (≥ 1 is true)
  std::array<int, kActions> contact_step{};  // at the chosen speed; rollout_steps+1 = none
  std::array<double, kActions> speed_m_s{};  // the governed forward speed of each action
  bool any_safe = false;                     // false: only the fallback is allowed
  bool turning_in_place = false;             // the allowed actions turn at v = 0
  // The command is (0, 0) whatever the action (shielded_velocity, choose_action); the one
  // allowed action is the latest-contact one, kept so a mask still has a bit set.
  bool stopped = false;
  ShieldReason reason = ShieldReason::kClear;
};

// What the rollout tests its samples against: one decision's obstacles. Distances are
// compared in the probe's own measure (any strictly increasing function of the distance:
// the memory compares squared distances, as it always did, so its results stay exact).
class ContactProbe {
 public:
  // The measure of distance_m ≥ 0.
  [[nodiscard]] virtual double measure(double distance_m) const = 0;
  // True when an obstacle lies nearer (in measure) than `limit` to the point (x_m, y_m).
  [[nodiscard]] virtual bool nearer_than(double x_m, double y_m, double limit) const = 0;
  // The measure of the nearest obstacle's distance from (x_m, y_m) when it is below
  // `limit`, else `limit`.
  [[nodiscard]] virtual double nearest(double x_m, double y_m, double limit) const = 0;
  // True when a robot centred at (x_m, y_m) at rollout sample `step` (1-based, at
  // step·horizon_s/rollout_steps from now) touches a moving obstacle where it will be then
  // (mapping::PeopleForecast). The probes of static obstacles have none.
  [[nodiscard]] virtual bool touches_moving(double x_m, double y_m, int step) const {
    (void)x_m;
    (void)y_m;
    (void)step;
    return false;
  }

 protected:
  ContactProbe() = default;
  ContactProbe(const ContactProbe&) = default;
  ContactProbe(ContactProbe&&) = default;
  ContactProbe& operator=(const ContactProbe&) = default;
  ContactProbe& operator=(ContactProbe&&) = default;
  ~ContactProbe() = default;
};

// The shield against any probe's obstacles (the arguments as below).
ShieldResult shield_actions(const ContactProbe& obstacles, const Pose2& pose,
                            double heading_error_rad, double speed_m_s, const ActionConfig& a,
                            const ShieldConfig& c, const std::array<float, kActions>& q,
                            const ViewMemory* views = nullptr, double omega_rad_s = 0.0,
                            const PersonSightings* people = nullptr);

// The mask for the current decision. `memory` = the shield's memory (memory_horizon_s);
// `heading_error_rad` as for action_velocity;
// `speed_m_s` = the robot's current forward speed (odometry). `q` orders the fallback.
// `views` (optional) adds the unseen-space test above; `omega_rad_s` = the robot's current
// turn rate (odometry), for keep_turn_direction_when_blocked; `people` (optional) the person
// sightings for the person stop (person_stop_distance_m; nullptr: no person stop).
ShieldResult shield_actions(const SectorMemory& memory, const Pose2& pose, double heading_error_rad,
                            double speed_m_s, const ActionConfig& a, const ShieldConfig& c,
                            const std::array<float, kActions>& q, const ViewMemory* views = nullptr,
                            double omega_rad_s = 0.0, const PersonSightings* people = nullptr);

// True when `people` has a sighting in the corridor ahead of `pose` within the person stop
// distance of the robot's front (false when the person stop is off or people is nullptr).
bool person_ahead(const PersonSightings* people, const Pose2& pose, const ShieldConfig& c);

// argmax of q over the allowed actions (lowest index on ties).
std::size_t shielded_greedy(const std::array<float, kActions>& q, const ShieldResult& r);

// The command for `action`: (governed speed, ω of the action); (0, 0) when r.stopped.
BodyVelocity shielded_velocity(std::size_t action, const ShieldResult& r, const ActionConfig& a);

// What a consumer commands for Q-values `q`: with a shield result, its greedy allowed action
// at the governed speed; without (nullptr), the plain greedy action (lowest index on ties,
// as Policy::greedy_action) at Eq. 7's speed. The firmware, the trainer's evaluation and the
// trace all pick their command here: the firmware once took the shield's action but Eq. 7's
// speed, which left the speed governor out of every HIL run.
struct ActionChoice {
  std::size_t action = kActions / 2;
  BodyVelocity velocity{};
};
ActionChoice choose_action(const std::array<float, kActions>& q, const ShieldResult* shield,
                           double heading_error_rad, const ActionConfig& a);

}  // namespace parallax::control
