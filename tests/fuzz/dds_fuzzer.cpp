// libFuzzer harness: validation of the commands that arrive over DDS
// (firmware/telemetry/dds/input_validation: rt/goal_pose, rt/parallax/estop) and the ROS
// time conversion it relies on. The validation is pure (no DDS types), so the fuzzer drives
// the fields of a received geometry_msgs/PoseStamped directly: stamp, frame_id and the
// seven pose doubles as raw bit patterns (NaN, infinities, subnormals included), plus the
// receiver's clock, near the stamp or anywhere in a sane range.
//
// Invariants (a violation traps): the verdict equals an independent statement of the rules
// (so nothing is accepted that breaks one, and nothing refused that meets all); an accepted
// goal is the input's point; every refusal is counted once under its reason; time
// conversion round-trips for every valid stamp.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "firmware/telemetry/dds/input_validation.hpp"
#include "firmware/telemetry/dds/ros_time.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

namespace dds = parallax::telemetry::dds;

double raw_double(FuzzedDataProvider& in) {
  const auto bits = in.ConsumeIntegral<std::uint64_t>();
  double d = 0.0;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

// The rules of validate_goal, restated in their documented order with long double times.
dds::InputReject expected(const dds::GoalPoseInput& g, const dds::GoalPolicy& p,
                          hal::TimeNs now_ns) {
  if (g.stamp_nanosec >= 1'000'000'000U) return dds::InputReject::kBadStamp;
  for (const double d : {g.x_m, g.y_m, g.z_m, g.qx, g.qy, g.qz, g.qw}) {
    if (std::isnan(d) || std::isinf(d)) return dds::InputReject::kNonFinite;
  }
  if (g.frame_id != p.frame_id) return dds::InputReject::kWrongFrame;
  const long double stamp = static_cast<long double>(g.stamp_sec) * 1e9L + g.stamp_nanosec;
  const long double now = static_cast<long double>(now_ns);
  if (stamp < now - static_cast<long double>(p.max_age_ns)) return dds::InputReject::kStale;
  if (stamp > now + static_cast<long double>(p.max_future_ns)) return dds::InputReject::kFuture;
  const dds::ArenaBounds& a = p.arena;
  if (g.x_m < a.x_min_m + a.wall_margin_m || g.x_m > a.x_max_m - a.wall_margin_m ||
      g.y_m < a.y_min_m + a.wall_margin_m || g.y_m > a.y_max_m - a.wall_margin_m) {
    return dds::InputReject::kOutsideArena;
  }
  return dds::InputReject::kNone;
}

void fuzz_goal(FuzzedDataProvider& in, dds::RejectionCounters& counters) {
  dds::GoalPoseInput g;
  g.stamp_sec = in.ConsumeIntegral<std::int32_t>();
  g.stamp_nanosec = in.ConsumeBool() ? in.ConsumeIntegralInRange<std::uint32_t>(0, 999'999'999U)
                                     : in.ConsumeIntegral<std::uint32_t>();
  const std::string frame = in.ConsumeRandomLengthString(32);
  g.frame_id = frame;
  // Plausible goals half of the time (so the time and arena rules are reached), raw bit
  // patterns otherwise.
  const bool plausible = in.ConsumeBool();
  double* fields[] = {&g.x_m, &g.y_m, &g.z_m, &g.qx, &g.qy, &g.qz, &g.qw};
  for (double* f : fields)
    *f = plausible ? in.ConsumeFloatingPointInRange<double>(-1.0, 7.0) : raw_double(in);

  // The receiver's clock: within +-3 s of the stamp, or anywhere in [0, 2^62) ns.
  const std::int64_t stamp_ns =
      static_cast<std::int64_t>(g.stamp_sec) * 1'000'000'000 + (g.stamp_nanosec % 1'000'000'000U);
  hal::TimeNs now_ns = 0;
  if (in.ConsumeBool()) {
    now_ns = stamp_ns + in.ConsumeIntegralInRange<std::int64_t>(-3'000'000'000, 3'000'000'000);
  } else {
    now_ns = in.ConsumeIntegralInRange<std::int64_t>(0, (std::int64_t{1} << 62) - 1);
  }

  dds::GoalPolicy policy;  // the firmware's defaults: 6 m x 6 m, frame "odom"
  if (in.ConsumeBool()) {
    policy.arena = {0.0, in.ConsumeFloatingPointInRange<double>(0.5, 50.0), 0.0,
                    in.ConsumeFloatingPointInRange<double>(0.5, 50.0), 0.2};
  }

  const dds::GoalVerdict v = dds::validate_goal(g, policy, now_ns);
  FUZZ_CHECK(v.reason == expected(g, policy, now_ns));
  if (v.accepted()) {
    FUZZ_CHECK(v.goal.x_m == g.x_m && v.goal.y_m == g.y_m && v.goal.stamp_ns == stamp_ns);
  }
  const std::uint64_t before = counters.total();
  counters.count(v.reason);
  FUZZ_CHECK(counters.total() == before + (v.accepted() ? 0U : 1U));
  FUZZ_CHECK(std::strcmp(dds::to_string(v.reason), "unknown") != 0);
}

void fuzz_estop(FuzzedDataProvider& in, dds::RejectionCounters& counters) {
  const auto raw = in.ConsumeIntegral<std::uint8_t>();
  const dds::EstopVerdict v = dds::validate_estop(raw);
  FUZZ_CHECK(v.accepted() == (raw <= 1));
  if (v.accepted()) FUZZ_CHECK(v.engage == (raw == 1));
  const std::uint64_t before = counters.get(dds::InputReject::kBadValue);
  counters.count(v.reason);
  FUZZ_CHECK(counters.get(dds::InputReject::kBadValue) == before + (v.accepted() ? 0U : 1U));
}

void fuzz_time(FuzzedDataProvider& in) {
  const auto sec = in.ConsumeIntegral<std::int32_t>();
  const auto nanosec = in.ConsumeIntegral<std::uint32_t>();
  const auto t = dds::from_ros_time(sec, nanosec);
  FUZZ_CHECK(t.has_value() == (nanosec < 1'000'000'000U));
  if (t) {
    const dds::RosTime back = dds::to_ros_time(*t);
    FUZZ_CHECK(back.sec == sec && back.nanosec == nanosec);
  }
  const dds::RosTime any = dds::to_ros_time(in.ConsumeIntegral<std::int64_t>());
  FUZZ_CHECK(any.nanosec < 1'000'000'000U);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  dds::RejectionCounters counters;
  // A stream of messages, as a subscriber would see them.
  while (in.remaining_bytes() > 0) {
    switch (in.ConsumeIntegralInRange<int>(0, 2)) {
      case 0:
        fuzz_goal(in, counters);
        break;
      case 1:
        fuzz_estop(in, counters);
        break;
      default:
        fuzz_time(in);
        break;
    }
  }
  return 0;
}
