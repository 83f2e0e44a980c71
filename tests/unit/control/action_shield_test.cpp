#include "firmware/control/action_shield.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "firmware/core/heap_monitor.hpp"
#include "tests/unit/control/shield_drive_step.hpp"

namespace parallax::control {
namespace {

SectorDistances free_frame() {
  SectorDistances d;
  d.nearest_m.fill(5.0);
  return d;
}

constexpr std::array<float, kActions> kPreferStraight{0, 1, 5, 1, 0};

TEST(ActionShield, EmptyMemoryAllowsEverything) {
  const SectorMemory m;
  const ShieldResult r = shield_actions(m, {0, 0, 0}, 0.0, 0.5, {}, {}, kPreferStraight);
  EXPECT_TRUE(r.any_safe);
  for (const bool a : r.allowed)
    EXPECT_TRUE(a);
  EXPECT_EQ(shielded_greedy(kPreferStraight, r), 2U);
}

// The deployed shield differs from the bare ShieldConfig in its options and margin only:
// the rollout geometry the shipped policy was selected with stays.
TEST(ActionShield, DeployedConfigIsTheBareOneWithEveryOptionOn) {
  constexpr ShieldConfig bare;
  constexpr ShieldConfig d = deployed_shield_config();
  EXPECT_FALSE(bare.avoid_unseen || bare.turn_in_place_when_blocked ||
               bare.keep_turn_direction_when_blocked);
  EXPECT_EQ(bare.memory_keep_within_m, 0.0);
  EXPECT_EQ(bare.memory_body_depth_m, 0.0);
  EXPECT_TRUE(d.avoid_unseen && d.turn_in_place_when_blocked && d.keep_turn_direction_when_blocked);
  EXPECT_FALSE(bare.contact_only_when_closer || bare.stop_when_blocked);
  EXPECT_TRUE(d.contact_only_when_closer && d.stop_when_blocked);
  EXPECT_DOUBLE_EQ(d.margin_m, 0.10);
  EXPECT_DOUBLE_EQ(d.memory_keep_within_m, 0.6);
  EXPECT_DOUBLE_EQ(d.memory_body_depth_m, 0.2);
  EXPECT_EQ(d.horizon_s, bare.horizon_s);
  EXPECT_EQ(d.rollout_steps, bare.rollout_steps);
  EXPECT_EQ(d.speed_levels, bare.speed_levels);
  EXPECT_EQ(d.memory_horizon_s, bare.memory_horizon_s);
  EXPECT_EQ(d.unseen_exempt_m, bare.unseen_exempt_m);
  EXPECT_EQ(bare.person_stop_distance_m, 0.0);
  EXPECT_DOUBLE_EQ(d.person_stop_distance_m, 0.8);
  EXPECT_EQ(on_grid(d, 0.04, 0.1).person_stop_distance_m, 0.0);
}

// A person walking across the robot's path, seen in frames 0.1 s apart at `depth_m` from the
// eye, `across_m` to the left of the optical axis at the first frame and `step_m` further
// per frame (negative: to the right); the robot stands at the origin facing +x.
PersonSightings walker(double depth_m, double across_m, double step_m, int frames,
                       const ShieldConfig& c = deployed_shield_config()) {
  const SectorMemoryConfig cam;
  PersonSightings p(cam, c.person_hold_s, c.person_moving_min_m_s);
  const CameraColumns k = CameraColumns::from(cam);
  for (int f = 0; f < frames; ++f) {
    const double y = across_m + step_m * f;  // the person's centre, 0.15 m wide a side
    p.begin_frame({0, 0, 0}, 0.1 * f);
    EXPECT_TRUE(p.add(k.cx_px - k.fx_px * (y + 0.15) / depth_m,
                      k.cx_px - k.fx_px * (y - 0.15) / depth_m, depth_m));
  }
  return p;
}

TEST(PersonStop, AWalkerInTheCorridorWithinTheStopDistanceStopsTheRobot) {
  const ShieldConfig c = deployed_shield_config();
  const SectorMemory empty;
  // 0.6 m ahead of the front (centre to front 0.2 m, eye 0.1 m ahead of the centre), crossing
  // at 1 m/s into the path.
  const PersonSightings p = walker(0.7, 0.3, -0.1, 3);
  ASSERT_TRUE(p.sighting(p.size() - 1).moving);
  ASSERT_TRUE(person_ahead(&p, {0, 0, 0}, c));
  // Driving at 0.5 m/s: stopped, (0, 0), whatever the policy wants.
  const ShieldResult r =
      shield_actions(empty, {0, 0, 0}, 0.0, 0.5, {}, c, kPreferStraight, nullptr, 0.0, &p);
  EXPECT_TRUE(r.stopped);
  EXPECT_FALSE(r.any_safe);
  EXPECT_EQ(r.reason, ShieldReason::kPersonStopped);
  EXPECT_STREQ(to_string(r.reason), "person-stopped");
  for (std::size_t k = 0; k < kActions; ++k) {
    EXPECT_EQ(shielded_velocity(k, r, {}).v_m_s, 0.0);
    EXPECT_EQ(shielded_velocity(k, r, {}).omega_rad_s, 0.0);
  }
  // Standing: the turns in place (free here), never forward.
  const ShieldResult s =
      shield_actions(empty, {0, 0, 0}, 0.0, 0.0, {}, c, kPreferStraight, nullptr, 0.0, &p);
  EXPECT_EQ(s.reason, ShieldReason::kPersonTurnInPlace);
  EXPECT_TRUE(s.turning_in_place);
  EXPECT_FALSE(s.allowed[kActions / 2]);
  const ActionChoice ch = choose_action(kPreferStraight, &s, 0.0, {});
  EXPECT_EQ(ch.velocity.v_m_s, 0.0);
  EXPECT_NE(ch.velocity.omega_rad_s, 0.0);
  // Without the sightings, or with the stop off, the same scene is clear.
  EXPECT_EQ(shield_actions(empty, {0, 0, 0}, 0.0, 0.5, {}, c, kPreferStraight).reason,
            ShieldReason::kClear);
  ShieldConfig off = c;
  off.person_stop_distance_m = 0.0;
  EXPECT_EQ(
      shield_actions(empty, {0, 0, 0}, 0.0, 0.5, {}, off, kPreferStraight, nullptr, 0.0, &p).reason,
      ShieldReason::kClear);
}

TEST(PersonStop, TheTurnsInPlaceAreOnlyThoseThatAreFree) {
  const ShieldConfig c = deployed_shield_config();
  const PersonSightings p = walker(0.7, 0.3, -0.1, 3);
  // Obstacles hugging the robot on every side: no turn is free, it stands.
  SectorMemory close;
  SectorDistances cam = free_frame();
  cam.nearest_m.fill(0.12);
  close.update(cam, {0, 0, 0}, 0.0);
  ShieldConfig seen = c;
  seen.avoid_unseen = false;
  // A circular robot turning in place sweeps nothing new. With every sample within reach
  // touching, the turns are not free once the robot is within reach (0.12 m from the eye):
  // it stands.
  ShieldConfig within_reach_touches = seen;
  within_reach_touches.contact_only_when_closer = false;
  const ShieldResult r = shield_actions(close, {0, 0, 0}, 0.0, 0.0, {}, within_reach_touches,
                                        kPreferStraight, nullptr, 0.0, &p);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.reason, ShieldReason::kPersonStopped);
  // The deployed shield counts only samples that come nearer: at rest the turns are free.
  const ShieldResult turns =
      shield_actions(close, {0, 0, 0}, 0.0, 0.0, {}, seen, kPreferStraight, nullptr, 0.0, &p);
  EXPECT_FALSE(turns.stopped);
  EXPECT_EQ(turns.reason, ShieldReason::kPersonTurnInPlace);
  EXPECT_FALSE(turns.allowed[2]);
  EXPECT_EQ(shielded_velocity(shielded_greedy(kPreferStraight, turns), turns, {}).v_m_s, 0.0);
  // Still braking from 0.3 m/s it does not turn yet (person_turn_below_m_s): it stands.
  const ShieldResult braking =
      shield_actions(close, {0, 0, 0}, 0.0, 0.3, {}, seen, kPreferStraight, nullptr, 0.0, &p);
  EXPECT_TRUE(braking.stopped);
}

TEST(PersonStop, OutsideTheCorridorBeyondTheDistanceOrStandingDoesNotStop) {
  const ShieldConfig c = deployed_shield_config();
  // Walking beside the path: 0.7 m to the left, not entering the corridor (0.3 m a side).
  const PersonSightings beside = walker(0.7, 0.9, -0.1, 3);
  EXPECT_FALSE(person_ahead(&beside, {0, 0, 0}, c));
  // In the path but 1.5 m ahead of the front.
  const PersonSightings far = walker(1.6, 0.3, -0.1, 3);
  EXPECT_FALSE(person_ahead(&far, {0, 0, 0}, c));
  // Standing in the path: passed like any obstacle (the governor), not a stop.
  const PersonSightings standing = walker(0.7, 0.0, 0.0, 4);
  EXPECT_FALSE(standing.sighting(standing.size() - 1).moving);
  EXPECT_FALSE(person_ahead(&standing, {0, 0, 0}, c));
  // ... unless the motion test is off (every person counts).
  ShieldConfig every = c;
  every.person_moving_min_m_s = 0.0;
  EXPECT_TRUE(person_ahead(&standing, {0, 0, 0}, every));
  // The robot turned away: the corridor follows the heading.
  const PersonSightings p = walker(0.7, 0.3, -0.1, 3);
  EXPECT_FALSE(person_ahead(&p, {0, 0, -0.9}, c));
}

// A standing person cut by the image's left border while the robot turns left: the box's
// cut end follows the border, its midpoint moves, the person does not.
TEST(PersonSightings, ABoxCutByTheBorderIsJudgedByTheEndItSees) {
  const SectorMemoryConfig cam;
  const CameraColumns k = CameraColumns::from(cam);
  PersonSightings p(cam, 0.3, 0.25);
  const double x = 0.8;  // the person's right edge, 0.8 m ahead of the eye, 0.25 m left
  const double y_right = 0.25;
  for (int f = 0; f < 3; ++f) {
    const double yaw = 0.1 * f;  // the robot turns left on the spot
    p.begin_frame({0, 0, yaw}, 0.1 * f);
    // The right edge in this frame's camera: rotate the point by −yaw (eye 0.1 m ahead).
    const double ex = 0.1 * std::cos(yaw);
    const double ey = 0.1 * std::sin(yaw);
    const double px = x + 0.1 - ex;
    const double py = y_right - ey;
    const double depth = std::cos(yaw) * px + std::sin(yaw) * py;
    const double lat = -std::sin(yaw) * px + std::cos(yaw) * py;
    EXPECT_TRUE(p.add(0.0, k.cx_px - k.fx_px * lat / depth, depth));
  }
  EXPECT_TRUE(p.sighting(p.size() - 1).cut_left);
  EXPECT_FALSE(p.sighting(p.size() - 1).moving);
}

TEST(PersonSightings, HoldAFrameAndForgetAfterTheHold) {
  const ShieldConfig c = deployed_shield_config();
  PersonSightings p = walker(0.7, 0.3, -0.1, 3);
  // A frame without the person (the detector missed them): the stop holds.
  p.begin_frame({0, 0, 0}, 0.3);
  EXPECT_TRUE(person_ahead(&p, {0, 0, 0}, c));
  // Gone for longer than the hold (0.3 s after the last sighting at 0.2 s).
  p.begin_frame({0, 0, 0}, 0.55);
  EXPECT_EQ(p.size(), 0U);
  EXPECT_FALSE(person_ahead(&p, {0, 0, 0}, c));
}

TEST(PersonSightings, RefusesBadInputAndStaysBounded) {
  PersonSightings p;
  EXPECT_FALSE(p.add(100.0, 200.0, 1.0));  // before any frame
  p.begin_frame({0, 0, 0}, 0.0);
  EXPECT_FALSE(p.add(100.0, 200.0, 0.0));
  EXPECT_FALSE(p.add(100.0, 200.0, std::nan("")));
  EXPECT_FALSE(p.add(std::nan(""), 200.0, 1.0));
  p.begin_frame({std::nan(""), 0, 0}, 0.1);
  EXPECT_FALSE(p.add(100.0, 200.0, 1.0));
  p.begin_frame({0, 0, 0}, 0.2);
  for (std::size_t i = 0; i < kMaxPersonSightings + 5; ++i)
    EXPECT_TRUE(p.add(100.0, 200.0, 1.0));
  EXPECT_EQ(p.size(), kMaxPersonSightings);
  EXPECT_EQ(p.evicted(), 5U);
  // The segment lies 1.1 m ahead of the centre (eye 0.1 m + depth 1 m), across the axis.
  EXPECT_NEAR(p.nearest_ahead_m({0, 0, 0}, 0.3), 1.1, 1e-9);
  EXPECT_TRUE(std::isinf(p.nearest_ahead_m({0, 0, 3.14159}, 0.3)));  // behind
}

TEST(ActionShield, WallAheadSlowsOrForbidsStraightButNotHardTurns) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[1] = cam.nearest_m[2] = cam.nearest_m[3] = 0.5;  // 0.6 m from the centre
  m.update(cam, {0, 0, 0}, 0.0);
  // Goal straight ahead: straight at 0.5 m/s drives into the wall within 1 s; a hard turn
  // (0.45 m/s, radius 0.3 m) never gets more than 0.33 m ahead.
  ShieldConfig forbid_only;
  forbid_only.speed_levels = 1;
  const ShieldResult f = shield_actions(m, {0, 0, 0}, 0.0, 0.3, {}, forbid_only, kPreferStraight);
  EXPECT_FALSE(f.allowed[2]);
  EXPECT_TRUE(f.allowed[0]);
  EXPECT_TRUE(f.allowed[4]);
  EXPECT_NE(shielded_greedy(kPreferStraight, f), 2U);
  // With the governor, straight stays allowed at a lower speed; the turns keep theirs.
  const ShieldResult g = shield_actions(m, {0, 0, 0}, 0.0, 0.3, {}, {}, kPreferStraight);
  EXPECT_TRUE(g.allowed[2]);
  EXPECT_LT(g.speed_m_s[2], action_velocity(2, 0.0, {}).v_m_s);  // slowed from 0.5 m/s
  EXPECT_GE(g.speed_m_s[2], 0.1 - 1e-12);
  EXPECT_NEAR(g.speed_m_s[0], action_velocity(0, 0.0, {}).v_m_s, 1e-12);
  const BodyVelocity v = shielded_velocity(2, g, {});
  EXPECT_EQ(v.v_m_s, g.speed_m_s[2]);
  EXPECT_EQ(v.omega_rad_s, 0.0);
}

TEST(ActionShield, ChooseActionCommandsTheGovernedSpeedWithAShield) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[1] = cam.nearest_m[2] = cam.nearest_m[3] = 0.5;
  m.update(cam, {0, 0, 0}, 0.0);
  constexpr std::array<float, kActions> kStraightOnly{0, 0, 5, 0, 0};
  const ShieldResult g = shield_actions(m, {0, 0, 0}, 0.0, 0.3, {}, {}, kStraightOnly);
  ASSERT_LT(g.speed_m_s[2], action_velocity(2, 0.0, {}).v_m_s);
  const ActionChoice shielded = choose_action(kStraightOnly, &g, 0.0, {});
  EXPECT_EQ(shielded.action, 2U);
  EXPECT_EQ(shielded.velocity.v_m_s, g.speed_m_s[2]);  // not Eq. 7's 0.5 m/s
  EXPECT_EQ(shielded.velocity.omega_rad_s, 0.0);
  // Without a shield: Eq. 7's speed, lowest index on ties.
  const ActionChoice plain = choose_action(kStraightOnly, nullptr, 0.0, {});
  EXPECT_EQ(plain.action, 2U);
  EXPECT_EQ(plain.velocity.v_m_s, action_velocity(2, 0.0, {}).v_m_s);
  const ActionChoice tie = choose_action({1, 3, 3, 0, 0}, nullptr, 0.2, {});
  EXPECT_EQ(tie.action, 1U);
  EXPECT_EQ(tie.velocity.omega_rad_s, action_velocity(1, 0.2, {}).omega_rad_s);
}

TEST(ActionShield, NoSafeActionLeavesTheLatestContactAsFallback) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m.fill(0.12);  // everything in view touches the footprint almost at once
  m.update(cam, {0, 0, 0}, 0.0);
  const ShieldResult r = shield_actions(m, {0, 0, 0}, 0.0, 0.5, {}, {}, kPreferStraight);
  EXPECT_FALSE(r.any_safe);
  int allowed = 0;
  for (const bool a : r.allowed)
    allowed += a ? 1 : 0;
  EXPECT_EQ(allowed, 1);
  const std::size_t pick = shielded_greedy(kPreferStraight, r);
  for (std::size_t k = 0; k < kActions; ++k)
    EXPECT_LE(r.contact_step[k], r.contact_step[pick]);
}

TEST(ActionShield, BlockedRobotTurnsInPlaceWhenAsked) {
  SectorMemory m;
  m.update(
      [] {
        SectorDistances d;
        d.nearest_m.fill(0.15);  // a wall 0.25 m from the centre across the whole view
        return d;
      }(),
      {0, 0, 0}, 0.0);
  ShieldConfig c;
  const ShieldResult plain = shield_actions(m, {0, 0, 0}, 0.0, 0.1, {}, c, kPreferStraight);
  ASSERT_FALSE(plain.any_safe);
  c.turn_in_place_when_blocked = true;
  const ShieldResult r = shield_actions(m, {0, 0, 0}, 0.0, 0.1, {}, c, kPreferStraight);
  EXPECT_TRUE(r.turning_in_place);
  EXPECT_FALSE(r.allowed[2]);  // ω = 0 at v = 0 would stand still for ever
  for (const std::size_t k : {0U, 1U, 3U, 4U}) {
    EXPECT_TRUE(r.allowed[k]) << k;
    EXPECT_EQ(r.speed_m_s[k], 0.0);
  }
  EXPECT_EQ(shielded_velocity(shielded_greedy(kPreferStraight, r), r, {}).v_m_s, 0.0);
}

// Blocked and already turning: only the turns of that sense stay allowed, so the best-Q
// turn cannot flip the robot back and forth (HIL random:6001 rocked for 47 s).
TEST(ActionShield, BlockedRobotKeepsTurningTheWayItTurnsWhenAsked) {
  SectorMemory m;
  SectorDistances wall;
  wall.nearest_m.fill(0.15);
  m.update(wall, {0, 0, 0}, 0.0);
  constexpr std::array<float, kActions> kPreferRight{0, 1, 2, 3, 9};  // action 4: hardest right
  ShieldConfig c;
  c.turn_in_place_when_blocked = true;
  c.keep_turn_direction_when_blocked = true;
  const ActionConfig a;
  ASSERT_GT(a.angular_rad_s[0], 0.0);  // actions 0, 1 turn left; 3, 4 right
  ASSERT_LT(a.angular_rad_s[4], 0.0);
  // Turning left at 1.2 rad/s: the right turns are taken away, the best left one wins.
  const ShieldResult left =
      shield_actions(m, {0, 0, 0}, 0.0, 0.0, a, c, kPreferRight, nullptr, 1.2);
  ASSERT_TRUE(left.turning_in_place);
  EXPECT_TRUE(left.allowed[0]);
  EXPECT_TRUE(left.allowed[1]);
  EXPECT_FALSE(left.allowed[3]);
  EXPECT_FALSE(left.allowed[4]);
  EXPECT_EQ(shielded_greedy(kPreferRight, left), 1U);
  // Turning right: the right turns stay, Q picks among them.
  const ShieldResult right =
      shield_actions(m, {0, 0, 0}, 0.0, 0.0, a, c, kPreferRight, nullptr, -1.2);
  EXPECT_FALSE(right.allowed[0]);
  EXPECT_EQ(shielded_greedy(kPreferRight, right), 4U);
  // Not turning (below keep_turn_min_rad_s), a NaN rate, or the option off: Q alone decides.
  for (const double w : {0.1, std::nan("")}) {
    const ShieldResult still =
        shield_actions(m, {0, 0, 0}, 0.0, 0.0, a, c, kPreferRight, nullptr, w);
    EXPECT_TRUE(still.allowed[0] && still.allowed[4]) << w;
  }
  c.keep_turn_direction_when_blocked = false;
  const ShieldResult off = shield_actions(m, {0, 0, 0}, 0.0, 0.0, a, c, kPreferRight, nullptr, 1.2);
  EXPECT_EQ(shielded_greedy(kPreferRight, off), 4U);
  // Not blocked: the option changes nothing.
  c.keep_turn_direction_when_blocked = true;
  const SectorMemory empty;
  const ShieldResult free_run =
      shield_actions(empty, {0, 0, 0}, 0.0, 0.3, a, c, kPreferRight, nullptr, 1.2);
  EXPECT_TRUE(free_run.any_safe);
  EXPECT_TRUE(free_run.allowed[4]);
}

TEST(ActionShield, UnseenSpaceCountsAsContactWithAViewMemory) {
  const SectorMemory empty;  // nothing known to be occupied
  ViewMemory views;
  ShieldConfig c;
  c.avoid_unseen = true;
  // No view at all: every rollout leaves the exempt disc into unseen space.
  const ShieldResult blind =
      shield_actions(empty, {0, 0, 0}, 0.0, 0.5, {}, c, kPreferStraight, &views);
  EXPECT_FALSE(blind.any_safe);
  // After a look ahead (free to 5 m), driving straight is fine; the hard left turn at
  // 0.45 m/s sweeps its front through the unseen area beside the robot.
  SectorDistances free;
  free.nearest_m.fill(5.0);
  views.update(free, {0, 0, 0}, 0.0);
  const ShieldResult r = shield_actions(empty, {0, 0, 0}, 0.0, 0.5, {}, c, kPreferStraight, &views);
  EXPECT_TRUE(r.allowed[2]);
  EXPECT_NEAR(r.speed_m_s[2], action_velocity(2, 0.0, {}).v_m_s, 1e-12);
  EXPECT_LT(r.speed_m_s[0], action_velocity(0, 0.0, {}).v_m_s - 1e-9);
  // Without the memory pointer the same call ignores views.
  const ShieldResult off = shield_actions(empty, {0, 0, 0}, 0.0, 0.5, {}, c, kPreferStraight);
  EXPECT_TRUE(off.allowed[0]);
  EXPECT_NEAR(off.speed_m_s[0], action_velocity(0, 0.0, {}).v_m_s, 1e-12);
}

// The bare shield's defaults never stop (the deployed one does, below); its result says which
// case each decision was.
TEST(ActionShield, TheResultSaysWhyAndTheBareDefaultsNeverStop) {
  const SectorMemory empty;
  EXPECT_EQ(shield_actions(empty, {0, 0, 0}, 0.0, 0.5, {}, {}, kPreferStraight).reason,
            ShieldReason::kClear);
  SectorMemory wall;
  SectorDistances cam = free_frame();
  cam.nearest_m[1] = cam.nearest_m[2] = cam.nearest_m[3] = 0.5;
  wall.update(cam, {0, 0, 0}, 0.0);
  EXPECT_EQ(shield_actions(wall, {0, 0, 0}, 0.0, 0.3, {}, {}, kPreferStraight).reason,
            ShieldReason::kGoverned);
  SectorMemory close;
  cam.nearest_m.fill(0.12);
  close.update(cam, {0, 0, 0}, 0.0);
  {
    const ShieldResult r =
        shield_actions(close, {0, 0, 0}, 0.0, 0.5, {}, ShieldConfig{}, kPreferStraight);
    EXPECT_FALSE(r.stopped);
    EXPECT_EQ(r.reason, ShieldReason::kLatestContact);
    EXPECT_GT(choose_action(kPreferStraight, &r, 0.0, {}).velocity.v_m_s, 0.0);
  }
  // The same scene with stop_when_blocked: (0, 0), whatever action is asked for.
  ShieldConfig stop;
  stop.stop_when_blocked = true;
  const ShieldResult s = shield_actions(close, {0, 0, 0}, 0.0, 0.5, {}, stop, kPreferStraight);
  EXPECT_TRUE(s.stopped);
  EXPECT_EQ(s.reason, ShieldReason::kStoppedBlocked);
  for (std::size_t k = 0; k < kActions; ++k) {
    EXPECT_EQ(shielded_velocity(k, s, {}).v_m_s, 0.0);
    EXPECT_EQ(shielded_velocity(k, s, {}).omega_rad_s, 0.0);
  }
}

// The memory shield the firmware deployed before it had contact_only_when_closer and
// stop_when_blocked: every rollout sample within reach touches, and with nothing free the
// latest contact is driven at the floor speed.
constexpr ShieldConfig creeping_deployed_shield() {
  ShieldConfig c = deployed_shield_config();
  c.contact_only_when_closer = false;
  c.stop_when_blocked = false;
  return c;
}

// Distance from (x, y) to the nearest point of the memory (the obstacles it holds).
double memory_clearance_m(const SectorMemory& m, double x_m, double y_m) {
  double best = 1e9;
  for (std::size_t i = 0; i < m.size(); ++i)
    best = std::min(best, std::hypot(m.point(i).x_m - x_m, m.point(i).y_m - y_m));
  return best;
}

// A wall across the whole view 0.17 m ahead of the eye (0.27 m from the centre: inside the
// deployed reach, 0.2 m footprint + 0.1 m margin, but not yet touching), found while the robot
// drives at 0.25 m/s turning right at full rate, its goal straight ahead beyond the wall.
// Every rollout touches at its first sample, turning in place included, so nothing is free.
struct BlockedScene {
  SectorMemory memory;
  double start_v_m_s = 0.25;
  double start_omega_rad_s = -1.5;
  BlockedScene() {
    SectorDistances wall;
    wall.nearest_m.fill(0.17);
    memory.update(wall, {0, 0, 0}, 0.0);
  }
};

// One decision in the blocked scene: the shield the robot deployed drove the best-Q action on
// at the floor speed (every action touches at step 1, so Q alone broke the tie); the deployed
// shield stops while moving, and at rest turns in place (nothing comes nearer).
TEST(ActionShield, BlockedTheDeployedShieldStopsInsteadOfCreepingAtTheFloorSpeed) {
  const BlockedScene s;
  const ActionConfig a;
  ASSERT_LT(memory_clearance_m(s.memory, 0, 0), 0.2 + deployed_shield_config().margin_m);
  ASSERT_GT(memory_clearance_m(s.memory, 0, 0), 0.2);
  const ShieldResult old =
      shield_actions(s.memory, {0, 0, 0}, 0.0, s.start_v_m_s, a, creeping_deployed_shield(),
                     kPreferStraight, nullptr, s.start_omega_rad_s);
  ASSERT_EQ(old.reason, ShieldReason::kLatestContact);
  EXPECT_EQ(choose_action(kPreferStraight, &old, 0.0, a).action, 2U);  // into the wall
  EXPECT_GT(choose_action(kPreferStraight, &old, 0.0, a).velocity.v_m_s, 0.09);

  const ShieldResult moving =
      shield_actions(s.memory, {0, 0, 0}, 0.0, s.start_v_m_s, a, deployed_shield_config(),
                     kPreferStraight, nullptr, s.start_omega_rad_s);
  EXPECT_EQ(moving.reason, ShieldReason::kStoppedBlocked);
  EXPECT_EQ(choose_action(kPreferStraight, &moving, 0.0, a).velocity.v_m_s, 0.0);
  EXPECT_EQ(choose_action(kPreferStraight, &moving, 0.0, a).velocity.omega_rad_s, 0.0);

  const ShieldResult at_rest = shield_actions(
      s.memory, {0, 0, 0}, 0.0, 0.0, a, deployed_shield_config(), kPreferStraight, nullptr, 0.0);
  EXPECT_EQ(at_rest.reason, ShieldReason::kTurnInPlace);
  const BodyVelocity turn = choose_action(kPreferStraight, &at_rest, 0.0, a).velocity;
  EXPECT_EQ(turn.v_m_s, 0.0);
  EXPECT_NE(turn.omega_rad_s, 0.0);
}

// The same scene in closed loop (10 Hz decisions, the firmware's ramp, the policy asking for
// the goal beyond the wall every decision): the old fallback crept into the wall at the floor
// speed; the deployed shield brakes without touching, and from rest never comes nearer.
TEST(ActionShield, BlockedInClosedLoopTheDeployedShieldNeverCreepsIntoContact) {
  const BlockedScene s;
  const ActionConfig a;
  struct Drive {
    double least_clearance_m = 1e9;
    double least_clearance_at_rest_m = 1e9;  // from the first decision at rest on
    double clearance_when_first_at_rest_m = -1.0;
    double final_clearance_m = 0.0;
    int latest_contact_decisions = 0;
  };
  const auto drive = [&](const ShieldConfig& c) {
    Drive out;
    Pose2 p{0, 0, 0};
    double v = s.start_v_m_s;
    double omega = s.start_omega_rad_s;
    const double dt = a.decision_period_s;
    for (int i = 0; i < 80; ++i) {
      const double clear = memory_clearance_m(s.memory, p.x_m, p.y_m);
      out.least_clearance_m = std::min(out.least_clearance_m, clear);
      if (v == 0.0 && out.clearance_when_first_at_rest_m < 0.0)
        out.clearance_when_first_at_rest_m = clear;
      if (out.clearance_when_first_at_rest_m >= 0.0)
        out.least_clearance_at_rest_m = std::min(out.least_clearance_at_rest_m, clear);
      if (clear < c.footprint_radius_m) break;  // contact
      const ShieldResult r =
          shield_actions(s.memory, p, 0.0 - p.yaw_rad, v, a, c, kPreferStraight, nullptr, omega);
      out.latest_contact_decisions += r.reason == ShieldReason::kLatestContact ? 1 : 0;
      const BodyVelocity cmd = choose_action(kPreferStraight, &r, -p.yaw_rad, a).velocity;
      test::shield_drive_step(p, v, cmd, c.accel_m_s2, dt);
      omega = cmd.omega_rad_s;
    }
    out.final_clearance_m = memory_clearance_m(s.memory, p.x_m, p.y_m);
    return out;
  };
  const Drive old = drive(creeping_deployed_shield());
  EXPECT_GT(old.latest_contact_decisions, 3);
  EXPECT_LT(old.least_clearance_m, 0.2);  // the old fallback: contact
  const Drive now = drive(deployed_shield_config());
  EXPECT_EQ(now.latest_contact_decisions, 0);
  EXPECT_GT(now.least_clearance_m, 0.2);               // braking from 0.25 m/s: no contact
  ASSERT_GE(now.clearance_when_first_at_rest_m, 0.0);  // it came to rest
  EXPECT_GE(now.least_clearance_at_rest_m, now.clearance_when_first_at_rest_m - 1e-9);
  EXPECT_GT(now.final_clearance_m, 0.2 + deployed_shield_config().margin_m);  // and got away
}

TEST(ActionShield, DoesNotAllocate) {
  ASSERT_TRUE(core::heap_monitor_active());
  static SectorMemory m;
  static PersonSightings people;
  SectorDistances cam = free_frame();
  cam.nearest_m[2] = 1.0;
  core::HeapRegion region;
  m.update(cam, {0, 0, 0}, 0.0);
  people.begin_frame({0, 0, 0}, 0.0);
  (void)people.add(100.0, 200.0, 0.7);
  const ShieldResult r = shield_actions(m, {0, 0, 0}, 0.0, 0.5, {}, {}, kPreferStraight);
  const ShieldResult p = shield_actions(m, {0, 0, 0}, 0.0, 0.5, {}, deployed_shield_config(),
                                        kPreferStraight, nullptr, 0.0, &people);
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_TRUE(r.any_safe);
  (void)p;
}

}  // namespace
}  // namespace parallax::control
