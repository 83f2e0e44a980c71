// PeopleForecast, the time-indexed grid shield and the people in the sectors: a walker
// rendered through the grid's camera (person_render.hpp) is tracked by a LocalMap with
// track_people, and the shield is asked about the robot's actions with and without the
// forecast.
#include "firmware/mapping/people_forecast.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "firmware/control/robot_configs.hpp"
#include "firmware/core/heap_monitor.hpp"
#include "firmware/mapping/grid_shield.hpp"
#include "firmware/mapping/local_map.hpp"
#include "firmware/mapping/people_sectors.hpp"
#include "tests/unit/mapping/person_render.hpp"

namespace parallax::mapping {
namespace {

using test::kFrame_s;
using test::Person;
using test::render;

constexpr std::size_t kStraight = control::kActions / 2;

std::unique_ptr<LocalMap> people_map() {
  LocalMapConfig cfg = local_map_config_for(config::kDefaultRobot, false, 0.06);
  cfg.track_people = true;
  return std::make_unique<LocalMap>(cfg);
}

control::ShieldConfig shield() {
  return control::with_robot(control::grid_shield_config(), config::kDefaultRobot);
}

// A robot standing at the origin facing +x watches a walker for 1.5 s; the walker's last
// position is `end`, its velocity (vx, vy) m/s. Returns the map after the last frame.
std::unique_ptr<LocalMap> watch_walker(const Person& end, double vx, double vy) {
  auto map = people_map();
  std::mt19937 rng(5);
  const GridPose robot{0.0, 0.0, 0.0};
  constexpr int kFrames = 15;
  for (int k = 0; k <= kFrames; ++k) {
    const double back_s = (kFrames - k) * kFrame_s;
    const Person p{end.x_m - vx * back_s, end.y_m - vy * back_s};
    (void)map->update(render(robot, {p}, {}, &rng), robot, k * kFrame_s, 4.0, 0.0);
  }
  return map;
}

control::ShieldResult decide(LocalMap& map, bool with_forecast, double speed_m_s) {
  const control::ShieldConfig c = shield();
  const control::ActionConfig a =
      control::with_robot(control::ActionConfig{}, config::kDefaultRobot);
  std::array<float, control::kActions> q{};
  const control::Pose2 pose{0.0, 0.0, 0.0};
  const PeopleForecast* people = with_forecast ? map.forecast_people({0.0, 0.0, 0.0}, c) : nullptr;
  return shield_actions(map.grid(), pose, 0.0, speed_m_s, a, c, q, nullptr, 0.0, people);
}

// A walker 1.0 m ahead and 0.5 m to the left, walking at 0.9 m/s towards the robot's path:
// where it is now it is clear of the straight path, but within the next second it walks
// into it. The
// static test (the grid, which holds no walker with track_people) lets the robot drive on
// at full speed; the forecast slows it or turns it away.
TEST(PeopleShield, RefusesDrivingWhereAWalkerWillBe) {
  auto map = watch_walker({1.0, 0.5}, -0.8, -0.4);
  ASSERT_EQ(map->tracker().confirmed_count(), 1U);
  const Track& t = map->tracker().tracks()[0];
  EXPECT_NEAR(t.vx_mps(), -0.8, 0.3);
  EXPECT_NEAR(t.vy_mps(), -0.4, 0.3);

  const control::ShieldResult plain = decide(*map, false, 0.4);
  EXPECT_EQ(plain.reason, control::ShieldReason::kClear);
  const control::BodyVelocity full = control::action_velocity(
      kStraight, 0.0, control::with_robot(control::ActionConfig{}, config::kDefaultRobot));
  EXPECT_DOUBLE_EQ(plain.speed_m_s[kStraight], full.v_m_s);

  const control::ShieldResult timed = decide(*map, true, 0.4);
  EXPECT_NE(timed.reason, control::ShieldReason::kClear);
  EXPECT_TRUE(!timed.allowed[kStraight] || timed.speed_m_s[kStraight] < full.v_m_s);
  EXPECT_LE(timed.contact_step[kStraight], shield().rollout_steps);
}

// A walker on the same line walking away: the forecast has it keep its distance, so the
// straight action keeps its full speed.
TEST(PeopleShield, WalkerWalkingAwayDoesNotSlowTheRobot) {
  auto map = watch_walker({1.6, 0.8}, 0.4, 0.2);
  ASSERT_EQ(map->tracker().confirmed_count(), 1U);
  const control::ShieldResult timed = decide(*map, true, 0.4);
  const control::BodyVelocity full = control::action_velocity(
      kStraight, 0.0, control::with_robot(control::ActionConfig{}, config::kDefaultRobot));
  EXPECT_TRUE(timed.allowed[kStraight]);
  EXPECT_DOUBLE_EQ(timed.speed_m_s[kStraight], full.v_m_s);
}

// The forecast follows the track's velocity and widens with time, up to max_inflation_m.
TEST(PeopleForecast, RollsTheTrackForwardWithGrowingReach) {
  auto map = watch_walker({2.0, 0.3}, 0.0, -1.0);
  const control::ShieldConfig c = shield();
  const PeopleForecast* f = map->forecast_people({0.0, 0.0, 0.0}, c);
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(f->size(), 1U);
  const PersonForecast& p = f->person(0);
  const auto last = static_cast<std::size_t>(f->steps());
  EXPECT_NEAR(p.y_m[last] - p.y_m[0], -1.0 * c.horizon_s, 0.3);
  EXPECT_NEAR(p.x_m[last], p.x_m[0], 0.2);
  const double base =
      c.footprint_radius_m + map->tracker().config().person_radius_m + f->config().margin_m;
  for (std::size_t s = 1; s <= last; ++s) {
    EXPECT_GE(p.reach_m[s], p.reach_m[s - 1]);
    EXPECT_LE(p.reach_m[s], base + f->config().max_inflation_m + 1e-12);
  }
  EXPECT_GT(p.reach_m[last], p.reach_m[0]);
  EXPECT_NEAR(p.start_distance_m, std::hypot(p.x_m[0], p.y_m[0]), 1e-9);
}

// Bad input: a NaN pose forecasts nobody (and touches nothing); steps outside the rollout
// touch nothing; without track_people there is no forecast.
TEST(PeopleForecast, BadInputForecastsNobody) {
  auto map = watch_walker({1.5, 0.0}, 0.0, -0.8);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const PeopleForecast* f = map->forecast_people({nan, 0.0, 0.0}, shield());
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->size(), 0U);
  EXPECT_FALSE(f->touches(1.5, 0.0, 1));
  f = map->forecast_people({0.0, 0.0, 0.0}, shield());
  ASSERT_EQ(f->size(), 1U);
  EXPECT_TRUE(f->touches(1.4, -0.08, 1));
  EXPECT_FALSE(f->touches(1.4, -0.08, 0));
  EXPECT_FALSE(f->touches(1.4, -0.08, f->steps() + 1));

  auto plain = std::make_unique<LocalMap>(local_map_config_for(config::kDefaultRobot, false, 0.06));
  EXPECT_EQ(plain->forecast_people({0.0, 0.0, 0.0}, shield()), nullptr);
}

// The sectors hold a walking person (out of the grid) at its disc's near edge, in every
// sector its disc overlaps; a person standing still is left to the grid.
TEST(PeopleSectors, WalkingPersonIsInTheSectorsItOverlaps) {
  auto map = watch_walker({2.0, 0.0}, 0.0, -0.8);
  ASSERT_EQ(map->tracker().confirmed_count(), 1U);
  const Track& t = map->tracker().tracks()[0];
  SectorRanges s;
  s.nearest_m.fill(5.0);
  add_people_to_sectors(s, map->tracker(), {0.0, 0.0, 0.0}, map->grid().config(), 0.3);
  const double edge = std::hypot(t.x_m(), t.y_m()) - map->tracker().config().person_radius_m;
  // Dead ahead: the centre sector; the disc (radius 0.25 at 2 m: ±7°) stays inside ±8°.
  EXPECT_NEAR(s.nearest_m[2], edge, 1e-9);
  EXPECT_DOUBLE_EQ(s.nearest_m[0], 5.0);
  EXPECT_DOUBLE_EQ(s.nearest_m[4], 5.0);
  // Only faster tracks count: at a threshold above its speed, nothing is added.
  SectorRanges slow;
  slow.nearest_m.fill(5.0);
  add_people_to_sectors(slow, map->tracker(), {0.0, 0.0, 0.0}, map->grid().config(), 5.0);
  EXPECT_DOUBLE_EQ(slow.nearest_m[2], 5.0);
}

// The motion state's closing speed: a walker coming straight at the robot closes at its
// speed in its sector (and the local map's view says so); one walking away, or across at
// constant range, closes at 0; sectors without a walker read 0.
TEST(PeopleSectors, ClosingSpeedIsTheVelocityTowardTheRobot) {
  auto coming = watch_walker({2.0, 0.0}, -0.8, 0.0);
  ASSERT_EQ(coming->tracker().confirmed_count(), 1U);
  const Track& t = coming->tracker().tracks()[0];
  std::array<double, kGridSectors> c{};
  people_closing_speeds(c, coming->tracker(), {0.0, 0.0, 0.0}, coming->grid().config(), 0.3);
  const double d = std::hypot(t.x_m(), t.y_m());
  EXPECT_NEAR(c[2], -(t.vx_mps() * t.x_m() + t.vy_mps() * t.y_m()) / d, 1e-12);
  EXPECT_NEAR(c[2], 0.8, 0.3);
  EXPECT_DOUBLE_EQ(c[0], 0.0);
  EXPECT_DOUBLE_EQ(c[4], 0.0);
  for (std::size_t k = 0; k < kGridSectors; ++k)
    EXPECT_DOUBLE_EQ(coming->view().closing_mps[k], c[k]) << k;
  // The view's closing speeds go into the motion state's five values.
  control::PolicyState s{};
  control::set_closing_speeds(s, sector_closing(coming->view()));
  EXPECT_FLOAT_EQ(s[control::kStateSize + 2], static_cast<float>(c[2]));

  auto leaving = watch_walker({2.0, 0.0}, 0.8, 0.0);
  auto across = watch_walker({2.0, 0.0}, 0.0, -0.8);
  for (const auto* m : {leaving.get(), across.get()}) {
    ASSERT_EQ(m->tracker().confirmed_count(), 1U);
    people_closing_speeds(c, m->tracker(), {0.0, 0.0, 0.0}, m->grid().config(), 0.3);
    EXPECT_LT(c[2], 0.15);  // across: only the track's velocity noise toward the robot
  }
  people_closing_speeds(c, leaving->tracker(), {0.0, 0.0, 0.0}, leaving->grid().config(), 0.3);
  EXPECT_DOUBLE_EQ(c[2], 0.0);
  // A pose that is not finite adds nothing.
  people_closing_speeds(c, coming->tracker(), {std::nan(""), 0.0, 0.0}, coming->grid().config());
  for (const double v : c)
    EXPECT_DOUBLE_EQ(v, 0.0);
}

// A person standing still is an obstacle in the grid, a walker is not (it would leave a
// trail of cells); both are tracked, only the walker is forecast.
TEST(PeopleSectors, StandingPersonStaysInTheGrid) {
  auto standing = watch_walker({2.0, 0.0}, 0.0, 0.0);
  auto walking = watch_walker({2.0, 0.0}, 0.0, -0.8);
  EXPECT_EQ(standing->tracker().confirmed_count(), 1U);
  EXPECT_LT(standing->view().sectors.nearest_m[2], 2.0);
  // Of 16 frames: the standing person's box is kept at most once or twice (its new track's
  // velocity is still noisy just after confirmation), the walker's from confirmation on.
  EXPECT_LE(standing->counters().person_boxes_excluded, 2U);
  EXPECT_GE(walking->counters().person_boxes_excluded, 10U);
  EXPECT_EQ(standing->forecast_people({0.0, 0.0, 0.0}, shield())->size(), 0U);
  EXPECT_EQ(walking->forecast_people({0.0, 0.0, 0.0}, shield())->size(), 1U);
}

TEST(PeopleShield, ForecastAndShieldDoNotAllocate) {
  auto map = watch_walker({1.0, 0.5}, -0.8, -0.4);
  ASSERT_TRUE(core::heap_monitor_active());
  const core::HeapRegion region;
  for (int k = 0; k < 10; ++k)
    (void)decide(*map, true, 0.4);
  EXPECT_EQ(region.allocations(), 0U);
}

}  // namespace
}  // namespace parallax::mapping
