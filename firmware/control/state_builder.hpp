// The policy's 7-value state, as in the paper (§2.1.1): five sector distances s_ob from
// perception and the goal's position s_pos = (distance, heading error) from odometry.
// One implementation, used by the firmware and by the training environment, so the two
// cannot drift apart.
//
// Sectors: the left image is cut into kSectors vertical bands of equal width, sector 0 at
// the left edge (obstacles to the robot's left), sector 4 at the right. An obstacle seen
// in image columns [u_left, u_right] counts in every sector it overlaps; each sector keeps
// the nearest distance. With nothing seen, a sector reads max_range_m.
//
// Normalisation (all values in [0, 1] or [-1, 1], what the network is trained on):
//   state[0..4] = clamp(sector distance, min_range_m, max_range_m) / max_range_m
//   state[5]    = min(goal distance, goal_range_m) / goal_range_m
//   state[6]    = heading error / pi, heading error = bearing to goal − yaw, in (-pi, pi]
//
// The motion state (a policy file with kPolicyFlagMotion, control/policy.hpp) has five more
// values, per sector (same order): how fast the tracked people in it come at the robot,
//   state[7..11] = clamp(closing speed, 0, kMaxClosingSpeedMps), m/s
// (mapping::add_people_closing; 0 with nobody walking there). They are raw metres per second;
// the policy file's input scale normalises them. The paper's seven values stay first, so a
// seven-input policy reads the same state it always read.
#pragma once

#include <array>
#include <cstddef>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/odometry.hpp"

namespace parallax::control {

inline constexpr std::size_t kSectors = 5;
inline constexpr std::size_t kStateSize = kSectors + 2;  // the paper's seven values
inline constexpr std::size_t kMotionStateSize = kStateSize + kSectors;
// Closing speeds saturate here: a running person, more than the walkers' 1.4 m/s.
inline constexpr double kMaxClosingSpeedMps = 3.0;

struct StateConfig {
  int image_width_px = config::kDefaultRobot.camera.width_px;  // with_robot sets another's
  // Nearer than this reads as this (stereo's near limit). Part of the policy's state
  // normalisation, recorded in the policy file: a trained policy's value, not the robot's.
  double min_range_m = 0.20;
  double max_range_m = 5.00;   // free sector; farther obstacles read as this
  double goal_range_m = 10.0;  // goal distances beyond this saturate
};

struct SectorDistances {
  std::array<double, kSectors> nearest_m{};
};

// Room for the motion state; a seven-input policy reads (and build_state writes) the first
// kStateSize values, the rest stay 0.
using PolicyState = std::array<float, kMotionStateSize>;

// Per sector, the fastest closing speed of the tracked people in it (m/s, ≥ 0).
struct SectorClosing {
  std::array<double, kSectors> closing_mps{};
};

class SectorAccumulator {
 public:
  explicit SectorAccumulator(const StateConfig& c) : cfg_(c) { clear(); }

  void clear();
  // An obstacle spanning image columns [u_left_px, u_right_px] (inclusive, any order) at
  // distance_m. Non-finite or non-positive distances are ignored (and counted).
  void add(double u_left_px, double u_right_px, double distance_m);
  // One dense column measurement (fused mode): the nearest thing in column u_px.
  void add_column(double u_px, double distance_m) { add(u_px, u_px, distance_m); }

  [[nodiscard]] const SectorDistances& distances() const { return d_; }
  [[nodiscard]] std::size_t rejected() const { return rejected_; }
  // Sector of column u_px (clamped to the image).
  [[nodiscard]] std::size_t sector_of(double u_px) const;

 private:
  StateConfig cfg_;
  SectorDistances d_{};
  std::size_t rejected_ = 0;
};

struct GoalRelative {
  double distance_m = 0.0;
  double heading_error_rad = 0.0;  // bearing to goal minus yaw, in (-pi, pi]
};

GoalRelative goal_relative(const Pose2& pose, double goal_x_m, double goal_y_m);

PolicyState build_state(const SectorDistances& sectors, const GoalRelative& goal,
                        const StateConfig& c);
// The motion state's five values (state[7..11]); a value that is not finite reads 0.
void set_closing_speeds(PolicyState& state, const SectorClosing& closing);

}  // namespace parallax::control
