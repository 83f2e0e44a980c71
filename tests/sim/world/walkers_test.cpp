// Reactive and blind walkers, crowd worlds and the at-fault classification of contacts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/crowd_world.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/map_image.hpp"
#include "sim_hal/world/obstacle_motion.hpp"
#include "sim_hal/world/walkers.hpp"
#include "sim_hal/world/world_compare.hpp"
#include "sim_hal/world/world_json.hpp"
#include "tests/sim/world/test_worlds.hpp"

namespace parallax::sim {
namespace {

using Vec = Eigen::Vector2d;
constexpr double kRobotR = 0.20;

// A 10 x 6 m room with one walker along y = 3 from x = 1 to x = 9 at 1 m/s.
World corridor(WalkerBehaviour b) {
  World w = test::empty_world(10, 6, {0.5, 0.5}, {9.5, 5.5});
  w.obstacles.push_back(make_walking_person(1, {{1, 3}, {9, 3}}, 1.0, 7));
  w.obstacles.back().walker = b;
  return w;
}

// Steps the world's walkers to t_end_s in 0.1 s slices with the robot standing at `robot`.
void run_standing(World& w, const Vec& robot, double t_end_s) {
  for (double t = 0.1; t <= t_end_s + 1e-9; t += 0.1)
    advance_walkers(w, t, {robot, {0, 0}, kRobotR});
}

double min_centre_distance_m(const World& w, const Vec& robot, double t_end_s) {
  double d = 1e9;
  for (double t = 0.0; t <= t_end_s; t += 0.01) {
    const Pose2d p = obstacle_pose_at(w.obstacles[0], t);
    d = std::min(d, (Vec(p.x_m, p.y_m) - robot).norm());
  }
  return d;
}

double max_lateral_m(const World& w, double t_end_s) {
  double d = 0.0;
  for (double t = 0.0; t <= t_end_s; t += 0.01)
    d = std::max(d, std::abs(obstacle_pose_at(w.obstacles[0], t).y_m - 3.0));
  return d;
}

TEST(Walkers, ReactiveWalkerAvoidsAStandingRobotInItsWay) {
  World w = corridor(WalkerBehaviour::kReactive);
  const Vec robot(5.0, 3.0);
  run_standing(w, robot, 12.0);
  const double r_walker = bounding_radius_m(w.obstacles[0]);
  EXPECT_GT(max_lateral_m(w, 12.0), 0.3);  // it stepped aside
  // It keeps most of its personal space, and it never touches the robot.
  EXPECT_GT(min_centre_distance_m(w, robot, 12.0), r_walker + kRobotR + 0.25);
  EXPECT_FALSE(first_contact(w, robot, robot, 0.0, 12.0).hit);
  // It still gets past: at the far end of its walk by 10 s (8 m at 1 m/s plus the detour).
  EXPECT_GT(obstacle_pose_at(w.obstacles[0], 10.0).x_m, 8.0);
  // A map to look at: the robot where it stood, the walker's polyline and its track.
  std::filesystem::create_directories(PARALLAX_MAPS_DIR);
  w.start = {robot.x(), robot.y(), 0.0};
  MapImageOptions opt;
  opt.t_s = 4.0;
  opt.draw_shortest_path = false;
  EXPECT_EQ(write_map_png(w, std::string(PARALLAX_MAPS_DIR) + "/reactive_walker.png", opt), "");
}

TEST(Walkers, BlindWalkerWalksIntoAStandingRobot) {
  World w = corridor(WalkerBehaviour::kBlind);
  const Vec robot(5.0, 3.0);
  run_standing(w, robot, 12.0);  // a no-op for blind walkers
  EXPECT_TRUE(w.obstacles[0].track.poses.empty());
  EXPECT_LT(max_lateral_m(w, 12.0), 1e-12);
  const Contact c = first_contact(w, robot, robot, 0.0, 12.0);
  ASSERT_TRUE(c.hit);
  EXPECT_EQ(c.obstacle_id, 1);
  // The robot stood still: not its fault.
  EXPECT_FALSE(robot_at_fault(c, {0, 0}));
}

TEST(Walkers, ReactiveWalkerThatDoesNotSeeTheRobotWalksItsPolyline) {
  World w = corridor(WalkerBehaviour::kReactive);
  const Vec behind(0.5, 3.0);  // behind it: outside its ±90° view while it walks east
  run_standing(w, behind, 6.0);
  for (double t = 0.0; t <= 6.0; t += 0.05) {
    const Pose2d a = obstacle_pose_at(w.obstacles[0], t);
    const Pose2d b = polyline_pose_at(w.obstacles[0], t);
    EXPECT_NEAR(a.x_m, b.x_m, 1e-9) << t;
    EXPECT_NEAR(a.y_m, b.y_m, 1e-9) << t;
  }
}

TEST(Walkers, SpeedAndAccelerationStayBounded) {
  World w = corridor(WalkerBehaviour::kReactive);
  // A robot driving at the walker along its line, 0.5 m/s: the walker must dodge it.
  const WalkerParams p;
  for (double t = 0.1; t <= 10.0 + 1e-9; t += 0.1)
    advance_walkers(w, t, {{8.0 - 0.5 * t, 3.0}, {-0.5, 0}, kRobotR});
  const WalkerTrack& tr = w.obstacles[0].track;
  ASSERT_GE(tr.poses.size(), 200U);
  const double top = p.max_speed_factor * 1.0;
  Vec v_prev(1.0, 0.0);  // it starts at its walking speed towards its second waypoint
  for (std::size_t k = 1; k < tr.poses.size(); ++k) {
    const Vec v =
        Vec(tr.poses[k].x_m - tr.poses[k - 1].x_m, tr.poses[k].y_m - tr.poses[k - 1].y_m) /
        tr.step_s;
    EXPECT_LE(v.norm(), top + 1e-9) << k;
    EXPECT_LE((v - v_prev).norm(), p.max_accel_m_s2 * tr.step_s + 1e-9) << k;
    v_prev = v;
  }
}

TEST(Walkers, SameWorldAndRobotGiveTheSameTracks) {
  for (const char* spec : {"random:3,moving=2,walkers=reactive", "crowd:4,n=8,walkers=reactive"}) {
    const LoadResult a = make_world(spec);
    const LoadResult b = make_world(spec);
    ASSERT_TRUE(a.ok()) << a.error;
    ASSERT_TRUE(b.ok()) << b.error;
    EXPECT_EQ(first_difference(*a.world, *b.world), "");
    World wa = *a.world;
    World wb = *b.world;
    const Vec s(wa.start.x_m, wa.start.y_m);
    const Vec dir = (wa.goal_m - s).normalized();
    // The robot drives the start-goal line at 0.4 m/s, seen every 0.1 s; wb is asked in
    // 0.05 s slices with the same robot inputs.
    auto robot_at = [&](int i) {
      const double t = i * 0.1;
      return RobotSeen{s + 0.4 * t * dir, 0.4 * dir, kRobotR};
    };
    for (int i = 1; i <= 150; ++i)
      advance_walkers(wa, i * 0.1, robot_at(i));
    for (int j = 1; j <= 300; ++j)
      advance_walkers(wb, j * 0.05, robot_at((j + 1) / 2));
    for (std::size_t i = 0; i < wa.obstacles.size(); ++i) {
      const auto& ta = wa.obstacles[i].track.poses;
      const auto& tb = wb.obstacles[i].track.poses;
      ASSERT_EQ(ta.size(), tb.size()) << spec;
      for (std::size_t k = 0; k < ta.size(); ++k) {
        ASSERT_EQ(ta[k].x_m, tb[k].x_m) << spec << " walker " << i << " step " << k;
        ASSERT_EQ(ta[k].y_m, tb[k].y_m) << spec << " walker " << i << " step " << k;
      }
    }
    // reset_walkers starts again from t = 0.
    reset_walkers(wa);
    for (const Obstacle& o : wa.obstacles)
      EXPECT_TRUE(o.track.poses.empty());
  }
}

TEST(Walkers, TrackDrivesPosesAndBreakpoints) {
  World w = corridor(WalkerBehaviour::kReactive);
  advance_walkers(w, 0.12, {{5, 3}, {0, 0}, kRobotR});
  const Obstacle& o = w.obstacles[0];
  ASSERT_TRUE(o.stepped());
  ASSERT_EQ(o.track.poses.size(), 4U);  // 0, 0.05, 0.10, 0.15 s: covers 0.12 s
  const auto bp = walk_breakpoints_s(o, 0.01, 0.2);
  ASSERT_EQ(bp.size(), 3U);
  EXPECT_NEAR(bp[0], 0.05, 1e-12);
  EXPECT_NEAR(bp[2], 0.15, 1e-12);
  // Linear between steps; after the last step it waits.
  const Pose2d mid = obstacle_pose_at(o, 0.075);
  EXPECT_NEAR(mid.x_m, 0.5 * (o.track.poses[1].x_m + o.track.poses[2].x_m), 1e-12);
  EXPECT_EQ(obstacle_pose_at(o, 5.0).x_m, o.track.poses.back().x_m);
}

TEST(Walkers, FieldOfView) {
  EXPECT_TRUE(walker_sees({0, 0}, 0.0, {3, 0}));
  EXPECT_TRUE(walker_sees({0, 0}, 0.0, {0.01, 2}));    // just inside ±90°
  EXPECT_FALSE(walker_sees({0, 0}, 0.0, {-0.01, 2}));  // just behind
  EXPECT_FALSE(walker_sees({0, 0}, 0.0, {4.5, 0}));    // too far
}

TEST(CrowdWorld, SpeedsInRangeStartAndGoalFree) {
  for (int n : {1, 5, 12}) {
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
      const std::string spec = "crowd:" + std::to_string(seed) + ",n=" + std::to_string(n);
      const LoadResult r = make_world(spec);
      ASSERT_TRUE(r.ok()) << spec << ": " << r.error;
      const World& w = *r.world;
      EXPECT_EQ(w.name, spec + ",radius=3");
      ASSERT_EQ(w.obstacles.size(), static_cast<std::size_t>(n));
      const Vec centre(0.5 * w.size_x_m, 0.5 * w.size_y_m);
      const Vec start(w.start.x_m, w.start.y_m);
      EXPECT_NEAR((start - centre).norm(), 3.0 + kCrowdEndOffset_m, 1e-9);
      EXPECT_NEAR((w.goal_m - centre).norm(), 3.0 + kCrowdEndOffset_m, 1e-9);
      EXPECT_NEAR((start + w.goal_m - 2.0 * centre).norm(), 0.0, 1e-9);  // opposite
      for (const Obstacle& o : w.obstacles) {
        EXPECT_TRUE(o.moving());
        EXPECT_EQ(o.walker, WalkerBehaviour::kBlind);
        EXPECT_GE(o.speed_m_s, kCrowdMinSpeed_m_s);
        EXPECT_LE(o.speed_m_s, kCrowdMaxSpeed_m_s);
        // Each walk crosses the circle: its ends are on either side of the centre.
        EXPECT_LT((o.waypoints_m[0] - centre).dot(o.waypoints_m[1] - centre), 0.0);
      }
      // Start and goal free of everyone over a whole walk cycle (blind walkers).
      for (double t = 0.0; t < 60.0; t += 0.1) {
        EXPECT_GT(clearance_at(w, start, t).distance_m, 0.0) << spec << " t " << t;
        EXPECT_GT(clearance_at(w, w.goal_m, t).distance_m, 0.0) << spec << " t " << t;
      }
    }
  }
}

TEST(CrowdWorld, ReactiveOptionAndNames) {
  const LoadResult r = make_world("crowd:9,walkers=reactive,n=3,radius=2.5");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.world->name, "crowd:9,n=3,radius=2.5,walkers=reactive");
  for (const Obstacle& o : r.world->obstacles)
    EXPECT_TRUE(o.reactive());
  // The same seed, blind: the same people on the same walks.
  const LoadResult b = make_world("crowd:9,n=3,radius=2.5");
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b.world->obstacles.size(), 3U);
  EXPECT_EQ(b.world->obstacles[1].waypoints_m[0], r.world->obstacles[1].waypoints_m[0]);
}

TEST(RandomWorld, WalkersOptionKeepsBlindWorldsAsTheyWere) {
  const LoadResult plain = make_world("random:5,moving=2");
  const LoadResult blind = make_world("random:5,moving=2,walkers=blind");
  const LoadResult reactive = make_world("random:5,walkers=reactive,moving=2");
  ASSERT_TRUE(plain.ok() && blind.ok() && reactive.ok());
  EXPECT_EQ(plain.world->name, "random:5,size=6x6,obstacles=8,moving=2");
  EXPECT_EQ(first_difference(*plain.world, *blind.world), "");
  EXPECT_EQ(reactive.world->name, "random:5,size=6x6,obstacles=8,moving=2,walkers=reactive");
  // Same layout; only the walkers' behaviour differs.
  World copy = *reactive.world;
  copy.name = plain.world->name;
  EXPECT_NE(first_difference(*plain.world, copy), "");
  for (Obstacle& o : copy.obstacles)
    o.walker = WalkerBehaviour::kBlind;
  EXPECT_EQ(first_difference(*plain.world, copy), "");
  int reactive_n = 0;
  for (const Obstacle& o : reactive.world->obstacles)
    reactive_n += o.reactive() ? 1 : 0;
  EXPECT_EQ(reactive_n, 2);
}

TEST(RandomWorld, CrossingWalksMakeRoomForMoreWalkers) {
  // Kept apart, six walks do not fit in a 6 x 6 m room; allowed to cross, they do.
  EXPECT_FALSE(make_world("random:1001,moving=6").ok());
  for (std::uint64_t seed = 1001; seed < 1011; ++seed) {
    const std::string spec = "random:" + std::to_string(seed) + ",moving=6,walks=cross";
    const LoadResult r = make_world(spec + ",walkers=reactive");
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(r.world->name, "random:" + std::to_string(seed) +
                                 ",size=6x6,obstacles=8,moving=6,walkers=reactive,walks=cross");
    int walking = 0;
    for (const Obstacle& o : r.world->obstacles)
      walking += o.reactive() ? 1 : 0;
    EXPECT_EQ(walking, 6);
  }
  const LoadResult bad = make_world("random:1,walks=maybe");
  EXPECT_EQ(bad.error, "random:1,walks=maybe: walks must be apart or cross, got \"maybe\"");
}

TEST(WalkerSpecs, BadSpecsAreRefusedWithAMessage) {
  const std::pair<const char*, const char*> cases[] = {
      {"random:1,walkers=sideways",
       "random:1,walkers=sideways: walkers must be blind or reactive, got \"sideways\""},
      {"random:1,walkers=", "random:1,walkers=: walkers must be blind or reactive, got \"\""},
      {"crowd:", "crowd:: seed must be a non-negative integer, got \"\""},
      {"crowd:x", "crowd:x: seed must be a non-negative integer, got \"x\""},
      {"crowd:1,n=0", "crowd:1,n=0: n must be 1..20, got 0"},
      {"crowd:1,n=21", "crowd:1,n=21: n must be 1..20, got 21"},
      {"crowd:1,n=two", "crowd:1,n=two: n must be an integer, got \"two\""},
      {"crowd:1,radius=1", "crowd:1,radius=1: radius must be 2..6, got 1"},
      {"crowd:1,radius=nan", "crowd:1,radius=nan: radius must be a number, got \"nan\""},
      {"crowd:1,n=3,n=4", "crowd:1,n=3,n=4: n is given twice"},
      {"crowd:1,walkers=fast",
       "crowd:1,walkers=fast: walkers must be blind or reactive, got "
       "\"fast\""},
      {"crowd:1,size=8x8",
       "crowd:1,size=8x8: unknown option \"size\" (expected n=N, radius=R, "
       "walkers=blind|reactive)"},
  };
  for (const auto& [spec, error] : cases) {
    const LoadResult r = make_world(spec);
    EXPECT_FALSE(r.ok()) << spec;
    EXPECT_EQ(r.error, error);
  }
}

TEST(WalkerSpecs, WorldFileWalkerField) {
  const LoadResult r = make_world("random:2,moving=1,walkers=reactive");
  ASSERT_TRUE(r.ok());
  const LoadResult back = world_from_json(world_to_json(*r.world));
  ASSERT_TRUE(back.ok()) << back.error;
  EXPECT_EQ(first_difference(*r.world, *back.world), "");
  const char* bad_value = R"({"size_x_m": 6, "size_y_m": 6, "start": {"x_m": 1, "y_m": 1},
    "goal_m": [5, 5], "obstacles": [{"id": 1, "kind": "person", "position_m": [3, 2],
    "waypoints_m": [[3, 2], [3, 4]], "speed_m_s": 1, "walker": "shy",
    "parts": [{"shape": "cylinder", "radius_m": 0.1, "z_max_m": 1}]}]})";
  const LoadResult e1 = world_from_json(bad_value);
  EXPECT_FALSE(e1.ok());
  EXPECT_EQ(e1.error,
            "obstacles[0].walker: unknown value \"shy\" (expected one of: blind, reactive)");
  const char* not_walking = R"({"size_x_m": 6, "size_y_m": 6, "start": {"x_m": 1, "y_m": 1},
    "goal_m": [5, 5], "obstacles": [{"id": 1, "kind": "person", "position_m": [3, 2],
    "walker": "reactive", "parts": [{"shape": "cylinder", "radius_m": 0.1, "z_max_m": 1}]}]})";
  const LoadResult e2 = world_from_json(not_walking);
  EXPECT_FALSE(e2.ok());
  EXPECT_NE(e2.error.find("obstacles[0].walker: \"reactive\" is for a walking obstacle"),
            std::string::npos)
      << e2.error;
}

// Contacts built by hand: robot centre at the origin, the touched point 0.2 m east.
Contact east_contact() {
  Contact c;
  c.hit = true;
  c.robot_centre_m = {0, 0};
  c.point_m = {0.2, 0};
  return c;
}

TEST(AtFault, RobotMovingIntoTheContactIsAtFault) {
  const Contact c = east_contact();
  EXPECT_TRUE(robot_at_fault(c, {0.3, 0}));
  EXPECT_TRUE(robot_at_fault(c, {0.3, 0.3}));  // obliquely into it
  EXPECT_NEAR(speed_into_contact_m_s(c, {0.3, 0.3}), 0.3, 1e-12);
}

TEST(AtFault, StoppedTurningOrMovingAwayIsNot) {
  const Contact c = east_contact();
  EXPECT_FALSE(robot_at_fault(c, {0, 0}));     // stopped (or turning on the spot)
  EXPECT_FALSE(robot_at_fault(c, {-0.3, 0}));  // moving away
  EXPECT_FALSE(robot_at_fault(c, {0, 0.5}));   // sliding past
  EXPECT_FALSE(robot_at_fault(c, {0.04, 0}));  // creeping below the threshold
  EXPECT_TRUE(robot_at_fault(c, {0.06, 0}));   // just above it
  Contact none = c;
  none.hit = false;
  EXPECT_FALSE(robot_at_fault(none, {1, 0}));
  Contact degenerate = c;
  degenerate.point_m = degenerate.robot_centre_m;  // no direction: never the robot's fault
  EXPECT_FALSE(robot_at_fault(degenerate, {1, 0}));
}

TEST(AtFault, DrivingIntoAPillarIsAtFault) {
  World w = test::empty_world(6, 6, {0.5, 3}, {5.5, 3});
  w.obstacles.push_back(make_pillar(1, {3, 3}, 0.2, 2.0, 1));
  const Vec p0(1, 3), p1(4, 3);
  const Contact c = first_contact(w, p0, p1, 0.0, 10.0);
  ASSERT_TRUE(c.hit);
  EXPECT_TRUE(robot_at_fault(c, (p1 - p0) / 10.0));
}

}  // namespace
}  // namespace parallax::sim
