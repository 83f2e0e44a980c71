// WalkMemory: a person pacing a line, rendered through the grid's camera (person_render.hpp)
// and tracked by the PersonTracker, is predicted across its turns, remembered while the
// camera looks away and taken up again by its next track; bad input and old walks are
// counted and dropped; nothing is allocated.
#include "firmware/mapping/walk_memory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/mapping/person_tracker.hpp"
#include "tests/unit/mapping/person_render.hpp"

namespace parallax::mapping {
namespace {

using test::kFrame_s;
using test::Person;
using test::render;

// To and fro between (3, -1) and (3, 1) at 0.8 m/s, starting at (3, -1): in front of a robot
// at the origin facing +x, within its view.
constexpr double kPace_mps = 0.8;
constexpr double kLength_m = 2.0;

Person pacer(double t_s) {
  const double u = std::fmod(kPace_mps * t_s, 2.0 * kLength_m);
  const double along = u <= kLength_m ? u : 2.0 * kLength_m - u;
  return {3.0, -1.0 + along};
}

struct Rig {
  PersonTracker tracker;
  WalkMemory walks;
  std::mt19937 rng{11};
  double t_s = 0.0;
  // Frames from t_s for `seconds`, the robot at the origin facing yaw_rad.
  void run(double seconds, double yaw_rad) {
    const int frames = static_cast<int>(std::lround(seconds / kFrame_s));
    const GridPose robot{0.0, 0.0, yaw_rad};
    for (int k = 0; k < frames; ++k) {
      t_s += kFrame_s;
      tracker.update(render(robot, {pacer(t_s)}, {}, &rng), robot, t_s);
      walks.update(tracker, t_s);
    }
  }
};

double distance_to_span_m(const WalkSpan& s, const Person& p) {
  const double ax = s.x1_m - s.x0_m;
  const double ay = s.y1_m - s.y0_m;
  const double len2 = ax * ax + ay * ay;
  const double u =
      len2 > 1e-12 ? std::clamp(((p.x_m - s.x0_m) * ax + (p.y_m - s.y0_m) * ay) / len2, 0.0, 1.0)
                   : 0.0;
  return std::hypot(p.x_m - (s.x0_m + u * ax), p.y_m - (s.y0_m + u * ay));
}

// How far the pacer at t_s is from where the walk may put them (one point once both ends
// are seen).
double error_m(const WalkSpan& p, double t_s) {
  return distance_to_span_m(p, pacer(t_s));
}

TEST(WalkMemory, PredictsAPacingPersonAcrossItsTurnsWhereConstantVelocityCannot) {
  Rig rig;
  rig.run(8.0, 0.0);  // more than a period (5 s): both ends seen
  ASSERT_EQ(rig.walks.walks().size(), 1U);
  const Walk& w = rig.walks.walks()[0];
  EXPECT_TRUE(rig.walks.trusted(w));
  EXPECT_TRUE(w.lo_is_end && w.hi_is_end);
  EXPECT_NEAR(w.hi_m() - w.lo_m(), kLength_m, 0.3);
  EXPECT_NEAR(w.pace_mps, kPace_mps, 0.1);
  ASSERT_EQ(rig.tracker.confirmed_count(), 1U);
  const Track& track = rig.tracker.tracks()[0];
  double worst_walk_m = 0.0;
  double worst_cv_m = 0.0;
  for (int half_s = 1; half_s <= 10; ++half_s) {  // a whole period ahead: two turns
    const double ahead = 0.5 * half_s;
    WalkSpan p;
    ASSERT_TRUE(rig.walks.predict_span(w, rig.t_s + ahead, p));
    worst_walk_m = std::max(worst_walk_m, error_m(p, rig.t_s + ahead));
    const TrackPrediction cv = rig.tracker.predict(track, ahead);
    const Person truth = pacer(rig.t_s + ahead);
    worst_cv_m = std::max(worst_cv_m, std::hypot(cv.x_m - truth.x_m, cv.y_m - truth.y_m));
  }
  EXPECT_LT(worst_walk_m, 0.5);
  EXPECT_GT(worst_cv_m, 1.5);
}

TEST(WalkMemory, RemembersThePersonOutOfViewAndTakesUpItsNextTrack) {
  Rig rig;
  rig.run(8.0, 0.0);
  ASSERT_EQ(rig.walks.walks().size(), 1U);
  rig.run(6.0, std::acos(-1.0));  // looking the other way: the tracker lets the person go
  EXPECT_EQ(rig.tracker.confirmed_count(), 0U);
  ASSERT_EQ(rig.walks.walks().size(), 1U);
  const Walk& remembered = rig.walks.walks()[0];
  EXPECT_EQ(remembered.track_id, 0U);
  WalkSpan p;
  ASSERT_TRUE(rig.walks.trusted(remembered));
  ASSERT_TRUE(rig.walks.predict_span(remembered, rig.t_s, p));
  EXPECT_LT(error_m(p, rig.t_s), 0.6);
  EXPECT_NEAR(p.unseen_s, 6.0, 0.3);

  rig.run(2.0, 0.0);  // looking again: a new track, the same walk
  ASSERT_EQ(rig.walks.walks().size(), 1U);
  EXPECT_NE(rig.walks.walks()[0].track_id, 0U);
  EXPECT_EQ(rig.walks.counters().adopted, 1U);
  EXPECT_EQ(rig.walks.counters().started, 1U);
}

// A perfect track of the pacer at t_s (position and velocity exact), seen or coasting.
Track perfect_track(double t_s, bool seen) {
  const Person now = pacer(t_s);
  const Person before = pacer(t_s - kFrame_s);
  Track t;
  t.id = 7;
  t.status = TrackStatus::kConfirmed;
  t.x << now.x_m, now.y_m, (now.x_m - before.x_m) / kFrame_s, (now.y_m - before.y_m) / kFrame_s;
  t.seen = seen;
  return t;
}

// Feeds the pacer's perfect track from frame `from` to frame `to` (times k · kFrame_s).
void feed_perfect(WalkMemory& walks, int from, int to, bool seen) {
  for (int k = from; k <= to; ++k) {
    const Track t = perfect_track(k * kFrame_s, seen);
    walks.update(std::span<const Track>(&t, 1), k * kFrame_s);
  }
}

TEST(WalkMemory, ATurnMadeOutOfViewMarksNoEnd) {
  WalkMemory walks;
  feed_perfect(walks, 1, 15, true);    // 1.2 m towards +y, seen
  feed_perfect(walks, 16, 40, false);  // unseen while it turns at y = 1 (t = 2.5 s)
  feed_perfect(walks, 41, 50, true);   // seen again, coming back
  ASSERT_EQ(walks.walks().size(), 1U);
  const Walk& w = walks.walks()[0];
  EXPECT_EQ(w.direction, w.uy > 0.0 ? -1 : 1);  // it knows the person came back ...
  EXPECT_FALSE(w.lo_is_end || w.hi_is_end);     // ... but not where they turned
  EXPECT_EQ(walks.counters().turns, 0U);
}

TEST(WalkMemory, AnEndIsLetGoWhenThePersonIsSeenWalkingOnPastIt) {
  WalkMemory walks;
  // Towards +y to y = 0.6, back for 0.5 s (a turn seen there), then on past it to y = 1.4:
  // someone who turned short of the end of their walk once, and walked on the next time.
  auto track_at = [](double y_m, double vy_mps) {
    Track t;
    t.id = 3;
    t.status = TrackStatus::kConfirmed;
    t.x << 3.0, y_m, 0.0, vy_mps;
    t.seen = true;
    return t;
  };
  double y = -1.0;
  double t_s = 0.0;
  auto step = [&](double vy_mps, int frames) {
    for (int k = 0; k < frames; ++k) {
      t_s += kFrame_s;
      y += vy_mps * kFrame_s;
      const Track t = track_at(y, vy_mps);
      walks.update(std::span<const Track>(&t, 1), t_s);
    }
  };
  step(0.8, 20);  // to y = 0.6
  step(-0.8, 5);  // a turn seen at y = 0.6
  ASSERT_EQ(walks.walks().size(), 1U);
  const bool up = walks.walks()[0].uy > 0.0;
  EXPECT_TRUE(up ? walks.walks()[0].hi_is_end : walks.walks()[0].lo_is_end);
  step(0.8, 15);  // on, in small steps, to y = 1.4: well past the end
  const Walk& w = walks.walks()[0];
  EXPECT_FALSE(up ? w.hi_is_end : w.lo_is_end);
  EXPECT_NEAR(up ? w.hi_m() - w.along_m(3.0, 1.4) : w.lo_m() - w.along_m(3.0, 1.4), 0.0, 1e-6);
}

TEST(WalkMemory, ASpanHoldsThePersonWhereverAnEndNotSeenIs) {
  WalkMemory walks;
  feed_perfect(walks, 1, 15, true);  // 1.2 m of the 2 m walk, towards its far end, then lost
  ASSERT_EQ(walks.walks().size(), 1U);
  const Walk& open = walks.walks()[0];
  ASSERT_FALSE(open.lo_is_end || open.hi_is_end);
  for (int k = 0; k <= 80; ++k) {  // 8 s unseen: the far end, its turn and the near end
    const double t_s = 1.5 + k * kFrame_s;
    WalkSpan span;
    ASSERT_TRUE(walks.predict_span(open, t_s, span));
    EXPECT_LT(distance_to_span_m(span, pacer(t_s)), 0.05) << "at " << t_s << " s";
    // Within a walk max_walk_m long that holds the stretch seen, wherever that walk lies.
    EXPECT_LE(std::hypot(span.x1_m - span.x0_m, span.y1_m - span.y0_m),
              2.0 * WalkMemoryConfig{}.max_walk_m - (open.hi_m() - open.lo_m()) + 1e-6);
  }
  WalkMemory both;
  feed_perfect(both, 1, 60, true);  // 6 s: both turns seen
  ASSERT_EQ(both.walks().size(), 1U);
  const Walk& closed = both.walks()[0];
  ASSERT_TRUE(closed.lo_is_end && closed.hi_is_end);
  WalkSpan span;
  ASSERT_TRUE(both.predict_span(closed, 9.0, span));  // 3 s unseen: one point, the person
  EXPECT_LT(std::hypot(span.x1_m - span.x0_m, span.y1_m - span.y0_m), 1e-6);
  EXPECT_LT(distance_to_span_m(span, pacer(9.0)), 0.15);
}

TEST(WalkMemory, ForgetsOldWalksAndCountsBadInput) {
  Rig rig;
  rig.run(8.0, 0.0);
  ASSERT_EQ(rig.walks.walks().size(), 1U);
  rig.walks.update(rig.tracker, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(rig.walks.counters().bad_input, 1U);
  EXPECT_EQ(rig.walks.walks().size(), 1U);  // nothing recorded is lost
  rig.run(WalkMemoryConfig{}.memory_s + 1.0, std::acos(-1.0));
  EXPECT_EQ(rig.walks.walks().size(), 0U);
  EXPECT_EQ(rig.walks.counters().forgotten, 1U);

  Rig back;
  back.run(3.0, 0.0);
  ASSERT_EQ(back.walks.walks().size(), 1U);
  ASSERT_GT(back.walks.walks()[0].samples, 10);
  back.walks.update(back.tracker, 1.0);  // time went back: a new mission, walks start again
  ASSERT_EQ(back.walks.walks().size(), 1U);
  EXPECT_EQ(back.walks.walks()[0].samples, 1);
  EXPECT_EQ(back.walks.counters().started, 2U);
}

TEST(WalkMemory, AllocatesNothing) {
  Rig rig;
  std::vector<CameraReadings> frames;
  for (int k = 1; k <= 100; ++k)
    frames.push_back(render({0.0, 0.0, 0.0}, {pacer(k * kFrame_s)}, {}, &rig.rng));
  ASSERT_TRUE(core::heap_monitor_active());
  const core::HeapRegion region;
  for (int k = 1; k <= 100; ++k) {
    rig.tracker.update(frames[static_cast<std::size_t>(k - 1)], {0.0, 0.0, 0.0}, k * kFrame_s);
    rig.walks.update(rig.tracker, k * kFrame_s);
    WalkSpan p;
    for (const Walk& w : rig.walks.walks())
      (void)rig.walks.predict_span(w, k * kFrame_s + 2.0, p);
  }
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(rig.walks.walks().size(), 1U);
}

}  // namespace
}  // namespace parallax::mapping
