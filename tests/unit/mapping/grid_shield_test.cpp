// The action shield on the occupancy grid (firmware/mapping/grid_shield.hpp): grids painted
// cell by cell through the camera interface, the robot beside, before and between
// obstacles. Every allowed action of the grid shield is re-rolled here with the shield's
// kinematics and must never bring the robot nearer an obstacle within reach than it is.
#include "firmware/mapping/grid_shield.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/mapping/local_map.hpp"
#include "tests/unit/control/shield_drive_step.hpp"
#include "tests/unit/mapping/grid_test_util.hpp"

namespace parallax::mapping {
namespace {

using control::ActionConfig;
using control::kActions;
using control::Pose2;
using control::ShieldConfig;
using control::ShieldReason;
using control::ShieldResult;

constexpr double kRes = 0.05;
constexpr std::array<float, kActions> kPreferStraight{0, 1, 5, 1, 0};
constexpr std::array<float, kActions> kPreferLeft{5, 3, 1, 0, 0};

// The memory shield the firmware deployed before it took the grid's two options (the old
// semantics: every sample within reach touches, the latest contact creeps at the floor speed)
// and the grid's.
constexpr ShieldConfig old_memory_shield() {
  ShieldConfig c = control::deployed_shield_config();
  c.contact_only_when_closer = false;
  c.stop_when_blocked = false;
  return c;
}
constexpr ShieldConfig kOld = old_memory_shield();
// The scenes below are laid out for a 0.10 m margin (the memory shield's); the grid's own
// margin is a parameter, the rules under test do not depend on it.
constexpr ShieldConfig grid_shield_with_memory_margin() {
  ShieldConfig c = control::grid_shield_config();
  c.margin_m = kOld.margin_m;
  return c;
}
constexpr ShieldConfig kGrid = grid_shield_with_memory_margin();

// A grid that only ever gains occupied cells: no clearing (miss 0), no bodies, no decay, no
// jump reset,
// so cells can be painted one at a time by looking at them.
GridConfig paint_config() {
  GridConfig c;
  c.miss_logodds = 0.0;
  c.body_depth_m = 0.0;  // exactly the painted cell
  c.decay_logodds_per_s = 0.0;
  c.max_jump_m = 1000.0;
  c.max_jump_rad = std::numbers::pi;
  return c;
}

double cell_centre(double v) {
  return (std::floor(v / kRes) + 0.5) * kRes;
}

struct Scene {
  std::unique_ptr<OccupancyGrid> g = test::make_grid(paint_config());

  // The cell holding (x, y) becomes occupied: one box reading straight ahead of a pose
  // looking at the cell's centre from 0.6 m.
  void cell(double x, double y) {
    const double cx = cell_centre(x);
    const double cy = cell_centre(y);
    const GridConfig& c = g->config();
    const GridPose eye = test::facing(cx, cy, 0.0, 0.6, c.mount_forward_m);
    const double u = 0.5 * (c.image_width_px - 1);
    g->begin_frame();
    (void)g->add_box(std::floor(u), std::ceil(u), 0.6);
    g->integrate(eye, 0.0);
    ASSERT_TRUE(g->occupied_at(cx, cy)) << cx << ", " << cy;
  }
  void wall(double x0, double y0, double x1, double y1) {
    const int n = static_cast<int>(std::hypot(x1 - x0, y1 - y0) / (0.5 * kRes)) + 1;
    for (int k = 0; k <= n; ++k)
      cell(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n);
  }
  // A person seen from above: a ring of cells.
  void person(double x, double y, double r) {
    for (int k = 0; k < 64; ++k) {
      const double a = 2.0 * std::numbers::pi * k / 64;
      cell(x + r * std::cos(a), y + r * std::sin(a));
    }
  }
  // Recentre the window on the robot (no readings).
  void place(const Pose2& robot) const { g->integrate({robot.x_m, robot.y_m, robot.yaw_rad}, 0.0); }
  [[nodiscard]] double clearance(double x, double y) const {
    return g->nearest_occupied_m(x, y, kMaxClearanceRadius_m);
  }
};

ShieldResult run(const Scene& s, const Pose2& p, double v_now, const ShieldConfig& c,
                 const std::array<float, kActions>& q = kPreferStraight, double omega = 0.0) {
  return shield_actions(*s.g, p, 0.0, v_now, ActionConfig{}, c, q, nullptr, omega);
}

control::BodyVelocity command(const ShieldResult& r, const std::array<float, kActions>& q) {
  return control::choose_action(q, &r, 0.0, ActionConfig{}).velocity;
}

// The test's own rollout of one allowed action with the shield's kinematics (ramp from v_now
// at accel_m_s2, midpoint heading, rollout_steps samples over horizon_s): every sample must
// keep at least the start's clearance, or lie beyond the reach.
void expect_never_closer(const Scene& s, const Pose2& p, double v_now, const ShieldResult& r,
                         const ShieldConfig& c) {
  const ActionConfig a;
  const double reach = c.footprint_radius_m + c.margin_m;
  const double d0 = s.clearance(p.x_m, p.y_m);
  for (std::size_t k = 0; k < kActions; ++k) {
    if (!r.allowed[k] || r.stopped) continue;
    const double dt = c.horizon_s / c.rollout_steps;
    const double dv = c.accel_m_s2 * dt;
    const double w = a.angular_rad_s[k];
    double x = p.x_m;
    double y = p.y_m;
    double th = p.yaw_rad;
    double v = v_now;
    for (int i = 1; i <= c.rollout_steps; ++i) {
      const double v_next = std::clamp(r.speed_m_s[k], v - dv, v + dv);
      const double vm = 0.5 * (v + v_next);
      x += vm * dt * std::cos(th + 0.5 * w * dt);
      y += vm * dt * std::sin(th + 0.5 * w * dt);
      th += w * dt;
      v = v_next;
      const double d = s.clearance(x, y);
      EXPECT_GE(d, std::min(reach, d0)) << "action " << k << " sample " << i;
    }
  }
}

int allowed_count(const ShieldResult& r) {
  return static_cast<int>(std::count(r.allowed.begin(), r.allowed.end(), true));
}

TEST(GridShield, AnEmptyGridAllowsEverythingAtFullSpeed) {
  Scene s;
  s.cell(4.0, 4.0);  // far away
  const ShieldResult r = run(s, {0, 0, 0}, 0.3, kGrid);
  EXPECT_TRUE(r.any_safe);
  EXPECT_EQ(allowed_count(r), 5);
  EXPECT_EQ(r.reason, ShieldReason::kClear);
  EXPECT_STREQ(control::to_string(r.reason), "clear");
  for (std::size_t k = 0; k < kActions; ++k)
    EXPECT_EQ(r.speed_m_s[k], control::action_velocity(k, 0.0, {}).v_m_s) << k;
}

// The realtime collision: the robot stood beside a person, facing a wall; with the old rule
// every rollout touched at its first sample (the person within reach), turning in place
// too, and the fallback crept forward at the 0.1 m/s floor. The grid shield commands v = 0;
// a turn it allows does not approach anything; once stopped, it turns in place.
TEST(GridShield, BlockedBesideAPersonTheRobotNoLongerCreepsForward) {
  Scene s;
  s.wall(0.33, -1.0, 0.33, 1.0);  // cell centres 0.325 ahead
  s.person(-0.05, 0.42, 0.15);    // the nearest cells ≈ 0.27 to the left: within reach
  const Pose2 p{0.0, 0.0, 0.0};
  s.place(p);
  const double d0 = s.clearance(0, 0);
  ASSERT_LT(d0, kGrid.footprint_radius_m + kGrid.margin_m);
  ASSERT_GT(d0, kGrid.footprint_radius_m);

  // The old rule, reproduced on the grid: nothing safe, no turn in place, forward at 0.1.
  const ShieldResult old = run(s, p, 0.1, kOld);
  ASSERT_FALSE(old.any_safe);
  ASSERT_FALSE(old.turning_in_place);
  EXPECT_EQ(old.reason, ShieldReason::kLatestContact);
  EXPECT_NEAR(command(old, kPreferStraight).v_m_s, 0.1, 1e-12);

  // The grid shield, still rolling at the creep speed.
  const ShieldResult r = run(s, p, 0.1, kGrid);
  EXPECT_FALSE(r.any_safe);  // every forward action approaches the wall or the person
  for (std::size_t k = 0; k < kActions; ++k)
    EXPECT_TRUE(!r.allowed[k] || r.stopped || r.turning_in_place) << k;
  EXPECT_TRUE(r.reason == ShieldReason::kTurnInPlace || r.reason == ShieldReason::kStoppedBlocked)
      << control::to_string(r.reason);
  EXPECT_EQ(command(r, kPreferStraight).v_m_s, 0.0);
  expect_never_closer(s, p, 0.1, r, kGrid);

  // At rest: turning in place moves nothing, so every turn is free; straight stays barred.
  const ShieldResult still = run(s, p, 0.0, kGrid);
  ASSERT_TRUE(still.turning_in_place);
  EXPECT_EQ(still.reason, ShieldReason::kTurnInPlace);
  EXPECT_FALSE(still.stopped);
  EXPECT_FALSE(still.allowed[2]);
  for (const std::size_t k : {0U, 1U, 3U, 4U})
    EXPECT_TRUE(still.allowed[k]) << k;
  const control::BodyVelocity v = command(still, kPreferStraight);
  EXPECT_EQ(v.v_m_s, 0.0);
  EXPECT_NE(v.omega_rad_s, 0.0);
  expect_never_closer(s, p, 0.0, still, kGrid);
}

// Facing a wall within reach at rest: the old rule marks every turn in place as contact (the
// wall stays within reach); the grid shield turns, and keeps an ongoing turn's sense.
TEST(GridShield, AWallWithinReachIsTurnedAwayFromInPlace) {
  Scene s;
  s.wall(0.28, -1.0, 0.28, 1.0);  // cell centres 0.275 ahead
  const Pose2 p{0.0, 0.0, 0.0};
  s.place(p);
  const ShieldResult old = run(s, p, 0.0, kOld);
  EXPECT_FALSE(old.turning_in_place);
  EXPECT_EQ(allowed_count(old), 1);
  const ShieldResult r = run(s, p, 0.0, kGrid, kPreferStraight, -1.2);  // turning right
  ASSERT_TRUE(r.turning_in_place);
  EXPECT_EQ(r.reason, ShieldReason::kTurnInPlace);
  EXPECT_STREQ(control::to_string(r.reason), "turn-in-place");
  EXPECT_FALSE(r.allowed[0] || r.allowed[1] || r.allowed[2]);
  EXPECT_TRUE(r.allowed[3] && r.allowed[4]);
  const control::BodyVelocity v = command(r, kPreferStraight);
  EXPECT_EQ(v.v_m_s, 0.0);
  EXPECT_LT(v.omega_rad_s, 0.0);
  expect_never_closer(s, p, 0.0, r, kGrid);
}

// Moving at 0.3 m/s onto a wall: even braking to turn in place carries the robot 4.5 cm into
// the reach, so nothing is free: it stops and says so.
TEST(GridShield, NothingFreeStopsAndSaysWhy) {
  Scene s;
  s.wall(0.33, -1.0, 0.33, 1.0);
  const Pose2 p{0.0, 0.0, 0.0};
  s.place(p);
  const ShieldResult old = run(s, p, 0.3, kOld);
  ASSERT_FALSE(old.any_safe);
  EXPECT_GT(command(old, kPreferStraight).v_m_s, 0.0);  // the old creep
  const ShieldResult r = run(s, p, 0.3, kGrid);
  EXPECT_FALSE(r.any_safe);
  EXPECT_FALSE(r.turning_in_place);
  ASSERT_TRUE(r.stopped);
  EXPECT_EQ(r.reason, ShieldReason::kStoppedBlocked);
  EXPECT_STREQ(control::to_string(r.reason), "stopped-blocked");
  EXPECT_EQ(allowed_count(r), 1);  // a mask keeps one bit
  for (std::size_t k = 0; k < kActions; ++k) {
    const control::BodyVelocity v = control::shielded_velocity(k, r, ActionConfig{});
    EXPECT_EQ(v.v_m_s, 0.0);
    EXPECT_EQ(v.omega_rad_s, 0.0);
  }
  const control::BodyVelocity v = command(r, kPreferStraight);
  EXPECT_EQ(v.v_m_s, 0.0);
  EXPECT_EQ(v.omega_rad_s, 0.0);
}

// A person beside and slightly behind, within reach, nothing ahead: the old rule forbids
// everything (the person touches at the first sample); the grid shield lets the robot drive
// on, away from the person (every allowed rollout re-rolled: none comes nearer).
TEST(GridShield, ARobotWithinReachMayDriveAway) {
  Scene s;
  s.person(-0.2, 0.40, 0.15);
  const Pose2 p{0.0, 0.0, 0.0};
  s.place(p);
  ASSERT_LT(s.clearance(0, 0), kGrid.footprint_radius_m + kGrid.margin_m);
  const ShieldResult old = run(s, p, 0.2, kOld);
  EXPECT_FALSE(old.any_safe);
  const ShieldResult r = run(s, p, 0.2, kGrid, kPreferLeft);
  EXPECT_TRUE(r.any_safe);
  EXPECT_FALSE(r.stopped || r.turning_in_place);
  EXPECT_TRUE(r.allowed[2]);
  EXPECT_TRUE(r.allowed[4]);
  EXPECT_GT(command(r, kPreferLeft).v_m_s, 0.0);
  expect_never_closer(s, p, 0.2, r, kGrid);
}

// A corridor 0.85 m between wall cell centres: straight on at full speed, the hard turns
// into the walls governed or forbidden.
TEST(GridShield, ACorridorIsDrivenStraightAtFullSpeed) {
  Scene s;
  s.wall(-1.0, 0.43, 3.0, 0.43);
  s.wall(-1.0, -0.43, 3.0, -0.43);
  const Pose2 p{0.0, 0.0, 0.0};
  s.place(p);
  for (const ShieldConfig& c : {kOld, kGrid}) {
    const ShieldResult r = run(s, p, 0.3, c);
    EXPECT_TRUE(r.allowed[2]);
    EXPECT_EQ(r.speed_m_s[2], control::action_velocity(2, 0.0, {}).v_m_s);
    EXPECT_EQ(r.reason, ShieldReason::kGoverned);
    EXPECT_TRUE(!r.allowed[0] || r.speed_m_s[0] < control::action_velocity(0, 0.0, {}).v_m_s);
    EXPECT_EQ(control::shielded_greedy(kPreferStraight, r), 2U);
    expect_never_closer(s, p, 0.3, r, c);
  }
}

// A corridor 0.55 m between cell centres: the walls 0.275 m from the robot's centre, inside
// its reach on both sides. The old rule stops everything; the grid shield drives straight on
// (the robot stands level with a wall cell, so no sample is nearer than that cell: off it, the
// distance to the cell centres wobbles by up to res²/(8·0.275) ≈ 1 mm along the wall).
TEST(GridShield, ANarrowCorridorWithinReachIsDrivenStraightOn) {
  Scene s;
  s.wall(-1.0, 0.28, 3.0, 0.28);
  s.wall(-1.0, -0.28, 3.0, -0.28);
  const Pose2 p{0.025, 0.0, 0.0};
  s.place(p);
  ASSERT_DOUBLE_EQ(s.clearance(p.x_m, p.y_m), 0.275);
  const ShieldResult old = run(s, p, 0.3, kOld);
  EXPECT_FALSE(old.any_safe);
  const ShieldResult r = run(s, p, 0.3, kGrid);
  EXPECT_TRUE(r.any_safe);
  EXPECT_TRUE(r.allowed[2]);
  EXPECT_EQ(r.speed_m_s[2], control::action_velocity(2, 0.0, {}).v_m_s);
  EXPECT_FALSE(r.allowed[0] || r.allowed[4]);
  expect_never_closer(s, p, 0.3, r, kGrid);
}

// A post 0.275 m beside the straight path (cell centre), outside the floor speed's reach
// (footprint + 0.04 m) and inside the full speed's with 0.2 m more per m/s above the floor.
// Without the speed term the straight action runs at full speed; with it a robot already fast
// may not pass that close, and a crawling one passes at a governed speed.
TEST(GridShield, AFastPassKeepsMoreRoomThanACrawl) {
  Scene s;
  s.cell(0.35, 0.29);
  const Pose2 p{0.0, 0.0, 0.0};
  s.place(p);
  ASSERT_DOUBLE_EQ(cell_centre(0.29), 0.275);
  ShieldConfig c = control::grid_shield_config();
  c.avoid_unseen = false;
  const double full_m_s = control::action_velocity(2, 0.0, {}).v_m_s;
  const double floor_m_s = ActionConfig{}.min_speed_fraction * ActionConfig{}.v_base_m_s;
  ASSERT_LT(c.footprint_radius_m + c.margin_m, 0.275);

  c.margin_per_speed_s = 0.0;
  const ShieldResult flat = run(s, p, full_m_s, c);
  EXPECT_TRUE(flat.allowed[2]);
  EXPECT_EQ(flat.speed_m_s[2], full_m_s);

  c.margin_per_speed_s = 0.2;
  ASSERT_GT(c.footprint_radius_m + c.margin_m + 0.2 * (full_m_s - floor_m_s), 0.275);
  const ShieldResult fast = run(s, p, full_m_s, c);
  EXPECT_FALSE(fast.allowed[2] && fast.speed_m_s[2] == full_m_s);
  const ShieldResult crawl = run(s, p, floor_m_s, c);
  EXPECT_TRUE(crawl.allowed[2]);
  EXPECT_LT(crawl.speed_m_s[2], full_m_s);
  EXPECT_GE(crawl.speed_m_s[2], floor_m_s);
  EXPECT_EQ(crawl.reason, ShieldReason::kGoverned);
  expect_never_closer(s, p, floor_m_s, crawl, c);
}

// The deployed grid shield's margins: at the floor speed a 0.4 m robot still fits a 0.5 m gap
// (a 0.05 m margin a side would close it), and the planner inflates by that same margin.
TEST(GridShield, TheDeployedMarginsLetTheRobotCrawlThroughAHalfMetreGap) {
  constexpr ShieldConfig c = control::grid_shield_config();
  EXPECT_LT(2.0 * (c.footprint_radius_m + c.margin_m), 0.5);
  EXPECT_GT(c.margin_m, kRes * std::numbers::sqrt2 / 2.0);  // covers a cell centre's offset
  EXPECT_GT(c.margin_per_speed_s, 0.0);
  const LocalMapConfig m = local_map_config_for(config::kDefaultRobot, true, c.margin_m);
  EXPECT_EQ(m.planner.inflation_margin_m, c.margin_m);
}

// Closed loop: beside a person, the policy wants to turn into them every decision. With the
// old rule the floor-speed fallback circles into the person; the grid shield never lets the
// clearance fall below where it started, and drives away.
TEST(GridShield, InClosedLoopTheClearanceNeverShrinks) {
  Scene s;
  s.person(-0.2, 0.40, 0.15);
  const double d0 = s.clearance(0, 0);
  ASSERT_LT(d0, kGrid.footprint_radius_m + kGrid.margin_m);
  struct Drive {
    double least_clearance_m;
    double travelled_m;
  };
  const auto drive = [&s](const ShieldConfig& c) {
    Pose2 p{0.0, 0.0, 0.0};
    double v = 0.0;
    Drive out{s.clearance(0, 0), 0.0};
    const double dt = 0.1;
    for (int i = 0; i < 40; ++i) {
      const ShieldResult r = run(s, p, v, c, kPreferLeft, 0.0);
      const control::BodyVelocity cmd = command(r, kPreferLeft);
      control::test::shield_drive_step(p, v, cmd, c.accel_m_s2, dt);
      out.least_clearance_m = std::min(out.least_clearance_m, s.clearance(p.x_m, p.y_m));
    }
    out.travelled_m = std::hypot(p.x_m, p.y_m);
    return out;
  };
  EXPECT_LT(drive(kOld).least_clearance_m, kGrid.footprint_radius_m);  // the old rule: contact
  const Drive grid = drive(kGrid);
  EXPECT_GE(grid.least_clearance_m, d0);
  EXPECT_GT(grid.travelled_m, 0.5);  // and it got away, not merely stood still
}

TEST(GridShield, ANonFinitePoseStops) {
  Scene s;
  s.cell(1.0, 0.0);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    const ShieldResult r = run(s, {bad, 0.0, 0.0}, 0.2, kGrid);
    EXPECT_TRUE(r.stopped);
    EXPECT_EQ(r.reason, ShieldReason::kStoppedBadPose);
    EXPECT_EQ(command(r, kPreferStraight).v_m_s, 0.0);
    EXPECT_EQ(allowed_count(r), 1);
  }
}

TEST(GridShield, ReasonsHaveNames) {
  for (const ShieldReason r :
       {ShieldReason::kClear, ShieldReason::kGoverned, ShieldReason::kTurnInPlace,
        ShieldReason::kStoppedBlocked, ShieldReason::kStoppedBadPose, ShieldReason::kLatestContact,
        ShieldReason::kPersonTurnInPlace, ShieldReason::kPersonStopped})
    EXPECT_NE(std::string(control::to_string(r)), "?");
  EXPECT_STREQ(control::to_string(ShieldReason::kGoverned), "governed");
  EXPECT_STREQ(control::to_string(ShieldReason::kLatestContact), "latest-contact");
}

TEST(GridShield, DoesNotAllocate) {
  ASSERT_TRUE(core::heap_monitor_active());
  Scene s;
  s.wall(0.33, -1.0, 0.33, 1.0);
  core::HeapRegion region;
  const ShieldResult r = run(s, {0, 0, 0}, 0.3, kGrid);
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_TRUE(r.stopped);
}

}  // namespace
}  // namespace parallax::mapping
