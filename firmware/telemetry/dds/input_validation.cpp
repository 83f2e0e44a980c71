#include "firmware/telemetry/dds/input_validation.hpp"

#include <cmath>

#include "firmware/telemetry/dds/ros_time.hpp"

namespace parallax::telemetry::dds {

const char* to_string(InputReject r) {
  switch (r) {
    case InputReject::kNone:
      return "none";
    case InputReject::kBadStamp:
      return "bad_stamp";
    case InputReject::kNonFinite:
      return "non_finite";
    case InputReject::kWrongFrame:
      return "wrong_frame";
    case InputReject::kStale:
      return "stale";
    case InputReject::kFuture:
      return "future";
    case InputReject::kOutsideArena:
      return "outside_arena";
    case InputReject::kBadValue:
      return "bad_value";
  }
  return "unknown";
}

GoalVerdict validate_goal(const GoalPoseInput& in, const GoalPolicy& policy, hal::TimeNs now_ns) {
  GoalVerdict v;
  const auto stamp_ns = from_ros_time(in.stamp_sec, in.stamp_nanosec);
  if (!stamp_ns) {
    v.reason = InputReject::kBadStamp;
    return v;
  }
  for (const double d : {in.x_m, in.y_m, in.z_m, in.qx, in.qy, in.qz, in.qw}) {
    if (!std::isfinite(d)) {
      v.reason = InputReject::kNonFinite;
      return v;
    }
  }
  if (in.frame_id != policy.frame_id) {
    v.reason = InputReject::kWrongFrame;
    return v;
  }
  // Differences in int64 cannot overflow here: |stamp| < 2^31 s and a sane clock are both
  // far inside +-2^62 ns.
  if (*stamp_ns < now_ns - policy.max_age_ns) {
    v.reason = InputReject::kStale;
    return v;
  }
  if (*stamp_ns > now_ns + policy.max_future_ns) {
    v.reason = InputReject::kFuture;
    return v;
  }
  const ArenaBounds& a = policy.arena;
  const bool inside =
      in.x_m >= a.x_min_m + a.wall_margin_m && in.x_m <= a.x_max_m - a.wall_margin_m &&
      in.y_m >= a.y_min_m + a.wall_margin_m && in.y_m <= a.y_max_m - a.wall_margin_m;
  if (!inside) {
    v.reason = InputReject::kOutsideArena;
    return v;
  }
  v.goal = GoalCommand{in.x_m, in.y_m, *stamp_ns};
  return v;
}

EstopVerdict validate_estop(std::uint8_t raw) {
  EstopVerdict v;
  if (raw > 1) {
    v.reason = InputReject::kBadValue;
    return v;
  }
  v.engage = raw == 1;
  return v;
}

}  // namespace parallax::telemetry::dds
