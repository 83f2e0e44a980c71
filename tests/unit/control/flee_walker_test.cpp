// ShieldConfig::flee_walkers_when_blocked: a blind walker coming up behind the robot faster
// than it can drive catches every action within the second (nothing is free) and would meet
// it where it stands; the robot drives on at full speed for the latest contact instead of
// stopping. Blocked by a wall alone, or with the option off, it stops as before.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "firmware/control/action_shield.hpp"

namespace parallax::control {
namespace {

// A wall across x = wall_x_m (distances in metres, the probe's measure) and, with `walker`,
// a person at (-0.8 + 1·t, 0) walking along +x at 1 m/s, touching a robot centred within
// 0.4 m of them; rollout sample s is at t = s · 0.1 s.
class WallAndWalker final : public ContactProbe {
 public:
  WallAndWalker(double wall_x_m, bool walker) : wall_x_m_(wall_x_m), walker_(walker) {}
  [[nodiscard]] double measure(double distance_m) const override { return distance_m; }
  [[nodiscard]] bool nearer_than(double x_m, double y_m, double limit) const override {
    return nearest(x_m, y_m, limit) < limit;
  }
  [[nodiscard]] double nearest(double x_m, double y_m, double limit) const override {
    (void)y_m;
    return std::min(limit, std::max(wall_x_m_ - x_m, 0.0));
  }
  [[nodiscard]] bool touches_moving(double x_m, double y_m, int step) const override {
    if (!walker_) return false;
    return std::hypot(x_m - (-0.8 + 0.1 * step), y_m) < 0.4;
  }

 private:
  double wall_x_m_;
  bool walker_;
};

ShieldConfig blocked_config(bool flee) {
  ShieldConfig c;
  c.stop_when_blocked = true;
  c.flee_walkers_when_blocked = flee;
  return c;
}

constexpr std::array<float, kActions> kQ{0, 1, 5, 1, 0};
constexpr std::size_t kStraight = kActions / 2;

constexpr double kNoWall_m = 100.0;
constexpr double kWall_m = 0.3;  // every action at the floor speed reaches it within 1 s
constexpr double kSpeed_m_s = 0.3;

TEST(FleeWalker, AWalkerThatWouldMeetTheRobotStandingMakesItDriveForTheLatestContact) {
  const WallAndWalker probe(kNoWall_m, true);
  const ShieldResult r =
      shield_actions(probe, {0, 0, 0}, 0.0, kSpeed_m_s, {}, blocked_config(true), kQ);
  EXPECT_FALSE(r.any_safe);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.reason, ShieldReason::kFleeWalker);
  EXPECT_EQ(std::count(r.allowed.begin(), r.allowed.end(), true), 1);
  ASSERT_TRUE(r.allowed[kStraight]);  // straight away from the walker: the latest contact
  const BodyVelocity full = action_velocity(kStraight, 0.0, ActionConfig{});
  EXPECT_DOUBLE_EQ(r.speed_m_s[kStraight], full.v_m_s);
  EXPECT_DOUBLE_EQ(shielded_velocity(shielded_greedy(kQ, r), r, ActionConfig{}).v_m_s, full.v_m_s);
  // Braking to a stand the robot is met at about t = 0.45 s; driving on, later.
  EXPECT_GT(r.contact_step[kStraight], 5);
  EXPECT_LE(r.contact_step[kStraight], ShieldConfig{}.rollout_steps);
}

TEST(FleeWalker, WithoutAWalkerOrWithTheOptionOffTheBlockedRobotStops) {
  const WallAndWalker wall_only(kWall_m, false);
  const ShieldResult alone =
      shield_actions(wall_only, {0, 0, 0}, 0.0, kSpeed_m_s, {}, blocked_config(true), kQ);
  EXPECT_FALSE(alone.any_safe);
  EXPECT_TRUE(alone.stopped);
  EXPECT_EQ(alone.reason, ShieldReason::kStoppedBlocked);

  const WallAndWalker probe(kWall_m, true);
  const ShieldResult off =
      shield_actions(probe, {0, 0, 0}, 0.0, 0.0, {}, blocked_config(false), kQ);
  EXPECT_TRUE(off.stopped);
  EXPECT_EQ(off.reason, ShieldReason::kStoppedBlocked);
}

// The grid's shield flees; the memory shield the shipped memory policy runs keeps its stop.
TEST(FleeWalker, OnTheGridOnly) {
  EXPECT_TRUE(grid_shield_config().flee_walkers_when_blocked);
  EXPECT_FALSE(deployed_shield_config().flee_walkers_when_blocked);
  EXPECT_FALSE(ShieldConfig{}.flee_walkers_when_blocked);
}

}  // namespace
}  // namespace parallax::control
