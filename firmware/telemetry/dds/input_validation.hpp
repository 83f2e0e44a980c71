// Validation of the commands that arrive over DDS (rt/goal_pose, rt/parallax/estop).
// Pure functions of plain values: no DDS types, no clock reads, no allocation, so they can
// be unit-tested exhaustively and fuzzed. A rejected input is never acted on; the caller
// counts it by reason (RejectionCounters) and reports the counts in rt/diagnostics.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "firmware/config/robot_params.hpp"
#include "firmware/telemetry/dds/ros_conventions.hpp"
#include "hal/clock.hpp"

namespace parallax::telemetry::dds {

enum class InputReject : std::uint8_t {
  kNone = 0,
  kBadStamp,      // nanosec >= 1e9: not a valid builtin_interfaces/Time
  kNonFinite,     // NaN or +-inf anywhere in the pose
  kWrongFrame,    // header.frame_id is not the frame goals must be given in
  kStale,         // stamp older than now - max_age_ns
  kFuture,        // stamp newer than now + max_future_ns (clock skew or a bad sender)
  kOutsideArena,  // goal not inside the arena, wall margin included
  kBadValue,      // a std_msgs/Bool whose byte is neither 0 nor 1
};
inline constexpr std::size_t kInputRejectCount = 8;

const char* to_string(InputReject r);

// The arena is [x_min, x_max] x [y_min, y_max] in the world frame; a goal must keep
// wall_margin_m from every wall (the robot's footprint radius: a goal the robot cannot
// stand on is never reached).
struct ArenaBounds {
  double x_min_m = 0.0;
  double x_max_m = 6.0;
  double y_min_m = 0.0;
  double y_max_m = 6.0;
  double wall_margin_m = config::kDefaultRobot.chassis.footprint_radius_m;
};

struct GoalPolicy {
  ArenaBounds arena{};
  std::string_view frame_id = kWorldFrame;  // must outlive the policy (a literal, or config)
  hal::TimeNs max_age_ns = 2 * hal::kNsPerS;
  hal::TimeNs max_future_ns = 500 * hal::kNsPerMs;
};

// The fields of a geometry_msgs/PoseStamped that matter, as received.
struct GoalPoseInput {
  std::int32_t stamp_sec = 0;
  std::uint32_t stamp_nanosec = 0;
  std::string_view frame_id;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double qx = 0.0;
  double qy = 0.0;
  double qz = 0.0;
  double qw = 1.0;
};

struct GoalCommand {
  double x_m = 0.0;
  double y_m = 0.0;
  hal::TimeNs stamp_ns = 0;
};

struct GoalVerdict {
  InputReject reason = InputReject::kNone;  // kNone: accepted
  GoalCommand goal{};                       // valid only when accepted
  [[nodiscard]] bool accepted() const { return reason == InputReject::kNone; }
};

// now_ns: the caller's clock, in the time base the senders stamp with (system time for ROS
// nodes, or the simulation time they share). Checks run in the order of InputReject.
// The orientation is not used (the goal is a point) but must be finite.
GoalVerdict validate_goal(const GoalPoseInput& in, const GoalPolicy& policy, hal::TimeNs now_ns);

struct EstopVerdict {
  InputReject reason = InputReject::kNone;
  bool engage = false;  // true: stop now; false: the operator releases the request
  [[nodiscard]] bool accepted() const { return reason == InputReject::kNone; }
};

// raw: the byte of std_msgs/Bool.data as it was on the wire.
EstopVerdict validate_estop(std::uint8_t raw);

class RejectionCounters {
 public:
  void count(InputReject r) {
    const auto i = static_cast<std::size_t>(r);
    if (r != InputReject::kNone && i < kInputRejectCount) ++counts_[i];
  }
  [[nodiscard]] std::uint64_t get(InputReject r) const {
    const auto i = static_cast<std::size_t>(r);
    return i < kInputRejectCount ? counts_[i] : 0;
  }
  [[nodiscard]] std::uint64_t total() const {
    std::uint64_t t = 0;
    for (const auto c : counts_)
      t += c;
    return t;
  }

 private:
  std::array<std::uint64_t, kInputRejectCount> counts_{};  // [0] (kNone) stays 0
};

}  // namespace parallax::telemetry::dds
