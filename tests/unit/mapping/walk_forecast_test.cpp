// The walks remembered in the shield's people forecast (LocalMapConfig::remember_walks): a
// person pacing a line in front of the robot is rendered through the grid's camera and
// tracked by a LocalMap; once the robot looks away and the tracker has let them go, the
// forecast still holds them where the walk says they are, and a robot driving there is
// refused. Without the walk memory the forecast is empty then.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "firmware/control/robot_configs.hpp"
#include "firmware/core/heap_monitor.hpp"
#include "firmware/mapping/grid_shield.hpp"
#include "firmware/mapping/local_map.hpp"
#include "firmware/mapping/people_forecast.hpp"
#include "tests/unit/mapping/person_render.hpp"

// A named namespace: the sanitizer lanes' unity builds compile this file with
// walk_memory_test.cpp and people_forecast_test.cpp, whose helpers have the same names.
namespace parallax::mapping::walk_forecast_test {
namespace {

using test::kFrame_s;
using test::Person;
using test::render;

// To and fro between (2, -0.8) and (2, 0.8) at 0.8 m/s: in view of a robot at the origin
// facing +x (both ends seen within the 8 s watched).
Person pacer(double t_s) {
  constexpr double kPace_mps = 0.8;
  constexpr double kLength_m = 1.6;
  const double u = std::fmod(kPace_mps * t_s, 2.0 * kLength_m);
  return {2.0, -0.8 + (u <= kLength_m ? u : 2.0 * kLength_m - u)};
}

control::ShieldConfig shield() {
  return control::with_robot(control::grid_shield_config(), config::kDefaultRobot);
}

struct Rig {
  std::unique_ptr<LocalMap> map;
  std::mt19937 rng{3};
  double t_s = 0.0;
  explicit Rig(bool remember_walks) {
    LocalMapConfig cfg = local_map_config_for(config::kDefaultRobot, false, 0.06);
    cfg.track_people = true;
    cfg.remember_walks = remember_walks;
    map = std::make_unique<LocalMap>(cfg);
  }
  // Frames for `seconds`, the robot at the origin turning from its heading to yaw_rad at
  // 1 rad/s at most (a faster turn is an odometry jump, which forgets the map).
  void run(double seconds, double yaw_rad) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds / kFrame_s)); ++k) {
      yaw_rad_ += std::clamp(yaw_rad - yaw_rad_, -kFrame_s, kFrame_s);
      t_s += kFrame_s;
      const GridPose robot{0.0, 0.0, yaw_rad_};
      (void)map->update(render(robot, {pacer(t_s)}, {}, &rng), robot, t_s, 4.0, 0.0);
    }
  }
  [[nodiscard]] GridPose pose() const { return {0.0, 0.0, yaw_rad_}; }

 private:
  double yaw_rad_ = 0.0;
};

TEST(WalkForecast, HoldsAPacingPersonTheTrackerLetGo) {
  Rig rig(true);
  rig.run(8.0, 0.0);
  rig.run(3.5, std::numbers::pi);  // looking away: the track is deleted 2 s after
  EXPECT_EQ(rig.map->tracker().tracks().size(), 0U);
  ASSERT_EQ(rig.map->walks().walks().size(), 1U);
  const PeopleForecast* f = rig.map->forecast_people(rig.pose(), shield());
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(f->size(), 1U);
  const PersonForecast& p = f->person(0);
  EXPECT_TRUE(p.walk);
  EXPECT_EQ(p.track_id, 0U);
  const double dt_s = shield().horizon_s / f->steps();
  for (int s = 0; s <= f->steps(); ++s) {  // the walk's place holds the pacer over the horizon
    const Person truth = pacer(rig.t_s + dt_s * s);
    EXPECT_LT(p.distance_m(truth.x_m, truth.y_m, static_cast<std::size_t>(s)), 0.5)
        << "sample " << s;
  }
  EXPECT_NEAR(p.start_distance_m, p.distance_m(0.0, 0.0, 0), 1e-12);
  const Person at = pacer(rig.t_s + dt_s);
  EXPECT_TRUE(f->touches(at.x_m, at.y_m, 1));
  EXPECT_FALSE(f->touches(-1.0, 0.0, 1));

  Rig forgetful(false);
  forgetful.run(8.0, 0.0);
  forgetful.run(3.5, std::numbers::pi);
  EXPECT_EQ(forgetful.map->forecast_people(forgetful.pose(), shield())->size(), 0U);
}

// In view, the walk stands for its track: one forecast, the walk's, not two.
TEST(WalkForecast, ATrackedPacerIsForecastOnceByItsWalk) {
  Rig rig(true);
  rig.run(8.0, 0.0);
  ASSERT_EQ(rig.map->tracker().confirmed_count(), 1U);
  const PeopleForecast* f = rig.map->forecast_people({0.0, 0.0, 0.0}, shield());
  ASSERT_EQ(f->size(), 1U);
  EXPECT_TRUE(f->person(0).walk);
  EXPECT_EQ(f->person(0).track_id, rig.map->tracker().tracks()[0].id);
}

TEST(WalkForecast, TheMapWithWalksDoesNotAllocate) {
  Rig rig(true);
  rig.run(8.0, 0.0);
  rig.run(6.0, std::numbers::pi);
  const GridPose robot = rig.pose();
  const CameraReadings empty = render(robot, {}, {}, &rig.rng);
  ASSERT_TRUE(core::heap_monitor_active());
  const core::HeapRegion region;
  for (int k = 1; k <= 10; ++k) {
    (void)rig.map->update(empty, robot, rig.t_s + k * kFrame_s, 4.0, 0.0);
    (void)rig.map->forecast_people(robot, shield());
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(rig.map->forecast_people(robot, shield())->size(), 1U);
}

}  // namespace
}  // namespace parallax::mapping::walk_forecast_test
