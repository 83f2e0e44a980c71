#include "firmware/telemetry/dds/input_validation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace parallax::telemetry::dds {
namespace {

constexpr hal::TimeNs kNow = 1'700'000'000LL * hal::kNsPerS + 250'000'000;

GoalPoseInput good_goal() {
  GoalPoseInput g;
  g.stamp_sec = static_cast<std::int32_t>(kNow / hal::kNsPerS);
  g.stamp_nanosec = static_cast<std::uint32_t>(kNow % hal::kNsPerS);
  g.frame_id = "odom";
  g.x_m = 3.0;
  g.y_m = 4.0;
  return g;
}

GoalPolicy policy() {
  GoalPolicy p;
  p.arena = ArenaBounds{0.0, 6.0, 0.0, 7.0, 0.2};
  return p;
}

TEST(ValidateGoal, AcceptsAGoodGoalAndReturnsItsPointAndStamp) {
  const GoalVerdict v = validate_goal(good_goal(), policy(), kNow);
  ASSERT_TRUE(v.accepted());
  EXPECT_EQ(v.goal.x_m, 3.0);
  EXPECT_EQ(v.goal.y_m, 4.0);
  EXPECT_EQ(v.goal.stamp_ns, kNow);
}

TEST(ValidateGoal, RejectsEveryNonFiniteField) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double GoalPoseInput::*fields[] = {&GoalPoseInput::x_m, &GoalPoseInput::y_m, &GoalPoseInput::z_m,
                                     &GoalPoseInput::qx,  &GoalPoseInput::qy,  &GoalPoseInput::qz,
                                     &GoalPoseInput::qw};
  for (auto f : fields) {
    for (double bad : {kNan, kInf, -kInf}) {
      GoalPoseInput g = good_goal();
      g.*f = bad;
      EXPECT_EQ(validate_goal(g, policy(), kNow).reason, InputReject::kNonFinite);
    }
  }
}

TEST(ValidateGoal, RejectsAWrongOrEmptyFrame) {
  for (const char* frame : {"map", "", "odom ", "ODOM", "base_link"}) {
    GoalPoseInput g = good_goal();
    g.frame_id = frame;
    EXPECT_EQ(validate_goal(g, policy(), kNow).reason, InputReject::kWrongFrame) << frame;
  }
}

TEST(ValidateGoal, RejectsStaleAndFutureStampsAtTheConfiguredLimits) {
  const GoalPolicy p = policy();
  auto at = [](hal::TimeNs t) {
    GoalPoseInput g = good_goal();
    g.stamp_sec = static_cast<std::int32_t>(t / hal::kNsPerS);
    g.stamp_nanosec = static_cast<std::uint32_t>(t % hal::kNsPerS);
    return g;
  };
  EXPECT_TRUE(validate_goal(at(kNow - p.max_age_ns), p, kNow).accepted());
  EXPECT_EQ(validate_goal(at(kNow - p.max_age_ns - 1), p, kNow).reason, InputReject::kStale);
  EXPECT_TRUE(validate_goal(at(kNow + p.max_future_ns), p, kNow).accepted());
  EXPECT_EQ(validate_goal(at(kNow + p.max_future_ns + 1), p, kNow).reason, InputReject::kFuture);
  // A zero stamp (a sender that did not stamp) is stale, not "time zero".
  GoalPoseInput zero = good_goal();
  zero.stamp_sec = 0;
  zero.stamp_nanosec = 0;
  EXPECT_EQ(validate_goal(zero, p, kNow).reason, InputReject::kStale);
}

TEST(ValidateGoal, RejectsAnOutOfRangeNanosecField) {
  GoalPoseInput g = good_goal();
  g.stamp_nanosec = 1'000'000'000;
  EXPECT_EQ(validate_goal(g, policy(), kNow).reason, InputReject::kBadStamp);
}

TEST(ValidateGoal, KeepsTheWallMarginOnEverySide) {
  const GoalPolicy p = policy();  // x in [0.2, 5.8], y in [0.2, 6.8]
  struct Case {
    double x, y;
    bool ok;
  };
  for (const Case c :
       {Case{0.2, 3.0, true}, Case{0.19, 3.0, false}, Case{5.8, 3.0, true}, Case{5.81, 3.0, false},
        Case{3.0, 0.2, true}, Case{3.0, 0.19, false}, Case{3.0, 6.8, true}, Case{3.0, 6.81, false},
        Case{-1.0, -1.0, false}, Case{1e300, 3.0, false}}) {
    GoalPoseInput g = good_goal();
    g.x_m = c.x;
    g.y_m = c.y;
    const GoalVerdict v = validate_goal(g, p, kNow);
    EXPECT_EQ(v.accepted(), c.ok) << c.x << "," << c.y;
    if (!c.ok) {
      EXPECT_EQ(v.reason, InputReject::kOutsideArena);
    }
  }
}

// Many random goals (fixed seed, mostly malformed): whatever is accepted satisfies every
// rule, and whatever satisfies every rule is accepted.
TEST(ValidateGoal, AcceptsExactlyTheGoalsThatMeetEveryRule) {
  std::mt19937_64 rng(7);
  const GoalPolicy p = policy();
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -1e308,
                             0.0,
                             0.2,
                             5.8};
  const char* frames[] = {"odom", "map", ""};
  std::uniform_real_distribution<double> coord(-2.0, 9.0);
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_int_distribution<std::int64_t> offset(-5 * hal::kNsPerS, 2 * hal::kNsPerS);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    GoalPoseInput g = good_goal();
    auto value = [&] { return pick(rng) == 0 ? specials[pick(rng) % 6] : coord(rng); };
    g.x_m = value();
    g.y_m = value();
    g.qz = pick(rng) == 0 ? specials[0] : 0.0;
    g.frame_id = frames[pick(rng) % 3];
    const hal::TimeNs t = kNow + offset(rng);
    g.stamp_sec = static_cast<std::int32_t>(t / hal::kNsPerS);
    g.stamp_nanosec = pick(rng) == 0 ? 1'000'000'000U + static_cast<std::uint32_t>(pick(rng))
                                     : static_cast<std::uint32_t>(t % hal::kNsPerS);
    const bool ok_stamp = g.stamp_nanosec < 1'000'000'000U;
    const hal::TimeNs stamp = static_cast<hal::TimeNs>(g.stamp_sec) * hal::kNsPerS +
                              static_cast<hal::TimeNs>(g.stamp_nanosec);
    const bool rules = ok_stamp && std::isfinite(g.x_m) && std::isfinite(g.y_m) &&
                       std::isfinite(g.qz) && g.frame_id == "odom" &&
                       stamp >= kNow - p.max_age_ns && stamp <= kNow + p.max_future_ns &&
                       g.x_m >= 0.2 && g.x_m <= 5.8 && g.y_m >= 0.2 && g.y_m <= 6.8;
    const GoalVerdict v = validate_goal(g, p, kNow);
    ASSERT_EQ(v.accepted(), rules) << i;
    if (v.accepted()) {
      ++accepted;
      EXPECT_EQ(v.goal.x_m, g.x_m);
      EXPECT_EQ(v.goal.stamp_ns, stamp);
    }
  }
  EXPECT_GT(accepted, 500);  // the sample really exercised both outcomes
  EXPECT_LT(accepted, 19000);
}

TEST(ValidateEstop, AcceptsZeroAndOneOnly) {
  EXPECT_TRUE(validate_estop(1).accepted());
  EXPECT_TRUE(validate_estop(1).engage);
  EXPECT_TRUE(validate_estop(0).accepted());
  EXPECT_FALSE(validate_estop(0).engage);
  for (int raw = 2; raw < 256; ++raw) {
    EXPECT_EQ(validate_estop(static_cast<std::uint8_t>(raw)).reason, InputReject::kBadValue);
  }
}

TEST(RejectionCounters, CountsPerReasonAndIgnoresNone) {
  RejectionCounters c;
  c.count(InputReject::kStale);
  c.count(InputReject::kStale);
  c.count(InputReject::kWrongFrame);
  c.count(InputReject::kNone);
  c.count(static_cast<InputReject>(200));
  EXPECT_EQ(c.get(InputReject::kStale), 2U);
  EXPECT_EQ(c.get(InputReject::kWrongFrame), 1U);
  EXPECT_EQ(c.get(InputReject::kNone), 0U);
  EXPECT_EQ(c.total(), 3U);
}

TEST(InputReject, EveryReasonHasADistinctName) {
  for (std::size_t i = 0; i < kInputRejectCount; ++i) {
    for (std::size_t j = i + 1; j < kInputRejectCount; ++j) {
      EXPECT_STRNE(to_string(static_cast<InputReject>(i)), to_string(static_cast<InputReject>(j)));
    }
  }
}

}  // namespace
}  // namespace parallax::telemetry::dds
