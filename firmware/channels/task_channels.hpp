// What the two periodic tasks hand each other (through exec::DoubleBuffer, so either may run
// on its own thread): perception's decision to control, control's pose to perception, and
// the camera's health to control (for the safety supervisor). All trivially copyable, fixed
// size. They sit a layer below the application (docs/layers.md) because telemetry, beside
// the application, carries decisions and hands operator commands to the control task.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/control/odometry.hpp"
#include "firmware/control/policy.hpp"
#include "firmware/control/state_builder.hpp"
#include "hal/clock.hpp"

namespace parallax::channels {

// Detections carried with a decision (telemetry, report): the highest-scoring ones.
inline constexpr std::size_t kDecisionDetections = 8;

struct DetectionSummary {
  float x0_px = 0.0F;
  float y0_px = 0.0F;
  float x1_px = 0.0F;
  float y1_px = 0.0F;
  float score = 0.0F;
  float distance_m = -1.0F;  // stereo distance of the box, -1 = no measurement
  std::uint8_t class_id = 0;
};

// The person tracker's live tracks carried with a decision (telemetry): all of them, as the
// tracker holds at most mapping::kMaxTracks (perception_task.cpp checks the two agree).
inline constexpr std::size_t kDecisionPeople = 16;

// One track, odometry frame: position (m), velocity (m/s) and the position's sigma (m, the
// larger axis of its covariance).
struct PersonSummary {
  std::uint32_t id = 0;
  float x_m = 0.0F;
  float y_m = 0.0F;
  float vx_mps = 0.0F;
  float vy_mps = 0.0F;
  float sigma_m = 0.0F;
  bool confirmed = false;
};

// What the person tracker refused since the mission began, per reason (mapping::
// TrackerCounters): a detection with a NaN or infinite depth, one outside the tracker's depth
// range or image columns, a detection or a new track with no room left (at capacity), and a
// pairing farther than a person can walk in the time. Cumulative, so a line that is dropped
// loses no count; the line where one grows is the frame it happened.
struct PeopleRefusals {
  std::uint32_t nonfinite_depth = 0;
  std::uint32_t out_of_range = 0;
  std::uint32_t at_capacity = 0;
  std::uint32_t jumps = 0;
};

// One output of the perception/decision task.
struct Decision {
  std::uint64_t sequence = 0;       // 1, 2, ... (0 = none yet)
  std::uint64_t frame_counter = 0;  // camera frame it was made from
  hal::TimeNs t_capture_ns = 0;     // that frame's capture time (HAL clock)
  hal::TimeNs t_decided_ns = 0;     // when the policy finished
  double v_m_s = 0.0;               // commanded forward speed (before the supervisor's scale)
  double w_rad_s = 0.0;             // commanded yaw rate
  control::PolicyState state{};     // the policy inputs: the first state_size are used
  std::uint8_t state_size = control::kStateSize;  // 7, or 12 with the motion state
  control::QValues q{};                           // the 5 Q-values
  std::uint8_t action = 0;           // argmax (over the shield's allowed actions when on)
  std::uint8_t allowed_mask = 0x1F;  // action shield: bit a = action a allowed (all: no shield)
  bool shield_fallback = false;      // the shield allowed no action; its fallback was taken
  control::Pose2 pose{};             // odometry pose the state was built from
  double goal_distance_m = 0.0;
  double heading_error_rad = 0.0;
  std::uint8_t detection_count = 0;  // all detections of the frame
  std::uint8_t detections_kept = 0;  // those in `detections`
  std::array<DetectionSummary, kDecisionDetections> detections{};
  // The local map (a policy with the occupancy grid): the point the state's goal distance and
  // heading referred to (the planner's subgoal when subgoal_active, else the mission goal),
  // odometry frame, and this frame's mapping::PlanStatus (kNoMap without a planner).
  bool subgoal_active = false;
  double target_x_m = 0.0;
  double target_y_m = 0.0;
  std::uint8_t plan_status = 3;  // mapping::PlanStatus::kNoMap
  // Why the shield allowed what it allowed (control::ShieldReason; kClear without a shield):
  // a robot that stops because nothing is free says so.
  std::uint8_t shield_reason = 0;
  // The local map's person tracker (LocalMapConfig's people tracking on): its live tracks
  // after this frame. people_tracked false: the tracker does not run, and telemetry leaves
  // the field out.
  bool people_tracked = false;
  std::uint8_t people_kept = 0;  // those in `people`
  std::array<PersonSummary, kDecisionPeople> people{};
  PeopleRefusals people_refused{};
};

// Control's odometry, for the state builder, and the goal control is driving to: perception
// takes the goal from here rather than from its own copy, so the state's goal distance and
// heading always refer to the goal control tests for "reached" (one owner, no disagreement
// after an operator's new goal).
struct PoseSample {
  hal::TimeNs t_ns = 0;
  control::Pose2 pose{};
  double v_m_s = 0.0;        // commanded forward speed (after ramps) at t_ns
  double omega_rad_s = 0.0;  // commanded turn rate (after ramps) at t_ns
  bool valid = false;        // false until both wheels' feedback initialised the odometry
  bool has_goal = false;     // goal_x_m/goal_y_m set (false: use the configured goal)
  double goal_x_m = 0.0;
  double goal_y_m = 0.0;
};

// Operator commands that arrived off the hot path (DDS, on the telemetry drain thread),
// already validated, for the control task. Cumulative, so that a command overwritten in the
// DoubleBuffer by a newer one is never lost: the newest goal wins, and any e-stop engage
// since the last read shows as a larger count.
struct OperatorCommand {
  std::uint64_t goal_sequence = 0;  // accepted goals so far (0 = none: keep the configured goal)
  double goal_x_m = 0.0;            // the newest accepted goal, world frame
  double goal_y_m = 0.0;
  std::uint64_t estop_engages = 0;  // accepted e-stop "true" messages so far
};

// Perception's view of the camera, for the safety supervisor.
struct CameraHealth {
  hal::TimeNs last_frame_time_ns = -1;  // capture time of the newest usable frame, -1 = none
  std::uint32_t frozen_frames = 0;      // consecutive frames with an identical image
  std::uint64_t frames = 0;             // frames processed
  std::uint64_t dropped_late = 0;       // frames older than one camera period, dropped
  bool disconnected = false;
};

}  // namespace parallax::channels
