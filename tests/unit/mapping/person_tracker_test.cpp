// PersonTracker: people rendered through the grid's camera model (a cylinder of radius
// kBodyRadius_m seen by the default robot's camera: its box columns and near-face depth,
// with pixel and stereo-like depth noise), and the local map's track_people path.
#include "firmware/mapping/person_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/mapping/local_map.hpp"
#include "tests/unit/mapping/person_render.hpp"

namespace parallax::mapping {
namespace {

using test::kBodyRadius_m;
using test::kFrame_s;
using test::Person;
using test::render;

PersonTrackerConfig default_config() {
  return person_tracker_config_for(grid_config_for(config::kDefaultRobot));
}

const Track* nearest_confirmed(const PersonTracker& tr, const Person& p) {
  const Track* best = nullptr;
  double best_d = 1e9;
  for (const Track& t : tr.tracks()) {
    if (!t.confirmed()) continue;
    const double d = std::hypot(t.x_m() - p.x_m, t.y_m() - p.y_m);
    if (d < best_d) {
      best_d = d;
      best = &t;
    }
  }
  return best;
}

const Track* by_id(const PersonTracker& tr, std::uint32_t id) {
  for (const Track& t : tr.tracks())
    if (t.id == id) return &t;
  return nullptr;
}

// A person crossing the view at 1.2 m/s, 3.6 m ahead of a robot driving at 0.3 m/s, on 20
// noise seeds: one confirmed track per run, within 0.3 m of the person, whose velocity error
// from 1 s to 2 s after the person appeared has an RMS under 0.2 m/s (the depth noise,
// about 0.1 m at 3 m, leaves single frames above that: none above 0.35 m/s).
TEST(PersonTracker, WalkerAcrossTheViewIsTrackedWithItsVelocity) {
  const double vy = -1.2;
  double sum2 = 0.0;
  double worst = 0.0;
  int n = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    PersonTracker tr(default_config());
    std::mt19937 rng(seed);
    for (int k = 0; k <= 20; ++k) {
      const double t = k * kFrame_s;
      const GridPose robot{0.3 * t, 0.0, 0.0};
      const Person p{3.6, 1.3 + vy * t};
      tr.update(render(robot, {p}, {}, &rng), robot, t);
      if (t < 1.0 - 1e-9) continue;
      const Track* trk = nearest_confirmed(tr, p);
      ASSERT_NE(trk, nullptr) << "seed " << seed << " t " << t;
      EXPECT_LT(std::hypot(trk->x_m() - p.x_m, trk->y_m() - p.y_m), 0.3)
          << "seed " << seed << " t " << t;
      const double e = std::hypot(trk->vx_mps(), trk->vy_mps() - vy);
      sum2 += e * e;
      worst = std::max(worst, e);
      ++n;
    }
    EXPECT_EQ(tr.counters().confirmations, 1U) << "seed " << seed;
    EXPECT_EQ(tr.confirmed_count(), 1U) << "seed " << seed;
  }
  ASSERT_EQ(n, 20 * 11);
  EXPECT_LT(std::sqrt(sum2 / n), 0.2);
  EXPECT_LT(worst, 0.35);
}

// Two people crossing in front of each other (the nearer hides the farther for a few
// frames, in the boxes and in the band): each keeps its track's identity.
TEST(PersonTracker, TwoCrossingPeopleKeepTheirIdentities) {
  PersonTracker tr(default_config());
  std::mt19937 rng(11);
  std::uint32_t id_a = 0;
  std::uint32_t id_b = 0;
  std::uint32_t hidden_frames = 0;
  for (int k = 0; k <= 30; ++k) {
    const double t = k * kFrame_s;
    const GridPose robot{0.0, 0.0, 0.0};
    const Person a{3.0, 1.5 - 1.0 * t};
    const Person b{4.0, -1.5 + 1.0 * t};
    const CameraReadings r = render(robot, {a, b}, {}, &rng);
    if (r.box_count < 2) ++hidden_frames;
    tr.update(r, robot, t);
    if (k == 8) {  // confirmed, before they meet (t = 1.5 s)
      const Track* ta = nearest_confirmed(tr, a);
      const Track* tb = nearest_confirmed(tr, b);
      ASSERT_NE(ta, nullptr);
      ASSERT_NE(tb, nullptr);
      id_a = ta->id;
      id_b = tb->id;
      ASSERT_NE(id_a, id_b);
    }
    if (k > 8) {
      const Track* ta = by_id(tr, id_a);
      const Track* tb = by_id(tr, id_b);
      ASSERT_NE(ta, nullptr) << "t " << t;
      ASSERT_NE(tb, nullptr) << "t " << t;
      EXPECT_LT(std::hypot(ta->x_m() - a.x_m, ta->y_m() - a.y_m), 0.4) << "t " << t;
      EXPECT_LT(std::hypot(tb->x_m() - b.x_m, tb->y_m() - b.y_m), 0.5) << "t " << t;
    }
  }
  EXPECT_GE(hidden_frames, 2U);  // the scene does hide one of them
  EXPECT_EQ(tr.confirmed_count(), 2U);
  EXPECT_EQ(tr.counters().confirmations, 2U);
}

// A person walking out of the view: the track coasts with growing uncertainty and is
// deleted max_coast_s after it was last seen.
TEST(PersonTracker, PersonLeavingTheViewCoastsThenIsDeleted) {
  const PersonTrackerConfig cfg = default_config();
  PersonTracker tr(cfg);
  std::mt19937 rng(3);
  double last_seen_s = -1.0;
  double deleted_at_s = -1.0;
  double last_sigma = 0.0;
  std::uint32_t id = 0;
  for (int k = 0; k <= 60 && deleted_at_s < 0.0; ++k) {
    const double t = k * kFrame_s;
    const GridPose robot{0.0, 0.0, 0.0};
    const Person p{3.0, 0.5 + 1.2 * t};  // leaves the 70° view on the left near t = 1.3 s
    const CameraReadings r = render(robot, {p}, {}, &rng);
    tr.update(r, robot, t);
    if (r.box_count > 0) {
      last_seen_s = t;
      if (id == 0 && tr.confirmed_count() == 1) id = tr.tracks()[0].id;
      continue;
    }
    ASSERT_NE(id, 0U);
    const Track* trk = by_id(tr, id);
    if (trk == nullptr) {
      deleted_at_s = t;
      break;
    }
    EXPECT_FALSE(trk->in_view);
    EXPECT_FALSE(trk->seen);
    EXPECT_GT(trk->position_sigma_m(), last_sigma) << "t " << t;  // grows every frame
    last_sigma = trk->position_sigma_m();
    EXPECT_GT(trk->y_m(), p.y_m - 0.6);  // still walking on, left
  }
  ASSERT_GT(last_seen_s, 0.5);
  ASSERT_GT(deleted_at_s, 0.0);
  EXPECT_GT(deleted_at_s - last_seen_s, cfg.max_coast_s - 1e-9);
  EXPECT_LE(deleted_at_s - last_seen_s, cfg.max_coast_s + kFrame_s + 1e-9);
  EXPECT_EQ(tr.counters().deleted_coasted, 1U);
  EXPECT_EQ(tr.counters().deleted_missed, 0U);
}

// A confirmed person who vanishes while in plain view (not hidden) is deleted after
// max_missed_visible_s, sooner than one who walked out of view.
TEST(PersonTracker, PersonMissedInPlainViewIsDeletedSooner) {
  const PersonTrackerConfig cfg = default_config();
  PersonTracker tr(cfg);
  const GridPose robot{0.0, 0.0, 0.0};
  for (int k = 0; k < 10; ++k)
    tr.update(render(robot, {{3.0, 0.0}}, {}, nullptr), robot, k * kFrame_s);
  ASSERT_EQ(tr.confirmed_count(), 1U);
  double gone_s = -1.0;
  for (int k = 10; k < 40 && gone_s < 0.0; ++k) {
    tr.update(render(robot, {}, {}, nullptr), robot, k * kFrame_s);
    if (tr.tracks().empty()) gone_s = k * kFrame_s - 0.9;
  }
  ASSERT_GT(gone_s, 0.0);
  EXPECT_GT(gone_s, cfg.max_missed_visible_s - 1e-9);
  EXPECT_LE(gone_s, cfg.max_missed_visible_s + kFrame_s + 1e-9);
  EXPECT_EQ(tr.counters().deleted_missed, 1U);
}

// False detections: a single frame, two frames in a row at one place (one short of
// confirm_hits), and two frames out of three at another (one track, two hits), never confirm;
// their tentative tracks are deleted.
TEST(PersonTracker, FalseDetectionsDoNotConfirm) {
  PersonTracker tr(default_config());
  const GridPose robot{0.0, 0.0, 0.0};
  for (int k = 0; k < 20; ++k) {
    CameraReadings r;
    if (k == 2) r.add_box(100.0F, 120.0F, 2.0F, BoxKind::kPerson);
    if (k == 8 || k == 9) r.add_box(200.0F, 215.0F, 3.0F, BoxKind::kPerson);
    if (k == 14 || k == 16) r.add_box(50.0F, 60.0F, 4.0F, BoxKind::kPerson);
    r.add_box(150.0F, 170.0F, 2.5F);  // an obstacle box: not a person, never tracked
    tr.update(r, robot, k * kFrame_s);
    EXPECT_EQ(tr.confirmed_count(), 0U) << "frame " << k;
    EXPECT_TRUE(tr.person_spans().empty());
  }
  EXPECT_EQ(tr.counters().births, 3U);
  EXPECT_EQ(tr.counters().confirmations, 0U);
  EXPECT_EQ(tr.counters().tentative_deleted, 3U);
  EXPECT_TRUE(tr.tracks().empty());
}

// NaN / inf / out-of-range depths, boxes off the image or with NaN columns, a pose that is
// not finite and time going back: counted per reason, never tracked, the state stays finite.
TEST(PersonTracker, BadInputIsCountedAndIgnored) {
  PersonTracker tr(default_config());
  const GridPose robot{0.0, 0.0, 0.0};
  for (int k = 0; k < 5; ++k) {
    CameraReadings r;
    r.add_box(100.0F, 120.0F, NAN, BoxKind::kPerson);
    r.add_box(100.0F, 120.0F, INFINITY, BoxKind::kPerson);
    r.add_box(100.0F, 120.0F, -INFINITY, BoxKind::kPerson);
    r.add_box(100.0F, 120.0F, -1.0F, BoxKind::kPerson);
    r.add_box(100.0F, 120.0F, 50.0F, BoxKind::kPerson);
    r.add_box(400.0F, 420.0F, 2.0F, BoxKind::kPerson);  // right of a 320 px image
    r.add_box(-60.0F, -20.0F, 2.0F, BoxKind::kPerson);  // left of it
    r.add_box(NAN, 120.0F, 2.0F, BoxKind::kPerson);
    r.add_box(100.0F, INFINITY, 2.0F, BoxKind::kPerson);
    tr.update(r, robot, k * kFrame_s);
  }
  const TrackerCounters& c = tr.counters();
  EXPECT_EQ(c.nonfinite_depth, 15U);
  EXPECT_EQ(c.depth_out_of_range, 10U);
  EXPECT_EQ(c.bad_column, 20U);
  EXPECT_EQ(c.detections, 0U);
  EXPECT_TRUE(tr.tracks().empty());

  // A real person, then a pose and a time that cannot be used.
  for (int k = 5; k < 10; ++k)
    tr.update(render(robot, {{2.5, 0.3}}, {}, nullptr), robot, k * kFrame_s);
  ASSERT_EQ(tr.confirmed_count(), 1U);
  tr.update(render(robot, {{2.5, 0.3}}, {}, nullptr), {NAN, 0.0, 0.0}, 1.0);
  tr.update(render(robot, {{2.5, 0.3}}, {}, nullptr), robot, NAN);
  tr.update(render(robot, {{2.5, 0.3}}, {}, nullptr), robot, 0.2);  // back in time
  EXPECT_EQ(tr.counters().nonfinite_pose, 1U);
  EXPECT_EQ(tr.counters().bad_time, 2U);
  ASSERT_EQ(tr.confirmed_count(), 1U);
  const Track& t = tr.tracks()[0];
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(std::isfinite(t.x(i)));
  EXPECT_TRUE(t.p.allFinite());
  EXPECT_NEAR(t.x_m(), 2.5, 0.1);
}

// At capacity: more person boxes than kMaxPersonDetections in a frame, more people than
// kMaxTracks; the excess is counted and dropped.
TEST(PersonTracker, CapacityIsCountedAndDropped) {
  PersonTracker tr(default_config());
  CameraReadings r;
  for (int i = 0; i < 40; ++i) {
    const auto f = static_cast<float>(i);
    r.add_box(8.0F * f, 8.0F * f + 6.0F, 1.0F + 0.1F * f, BoxKind::kPerson);
  }
  tr.update(r, {0.0, 0.0, 0.0}, 0.0);
  EXPECT_EQ(tr.counters().detections, kMaxPersonDetections);
  EXPECT_EQ(tr.counters().detections_dropped, 40U - kMaxPersonDetections);
  EXPECT_EQ(tr.counters().births, kMaxTracks);
  EXPECT_EQ(tr.counters().births_dropped, kMaxPersonDetections - kMaxTracks);
  EXPECT_EQ(tr.tracks().size(), kMaxTracks);
}

TEST(PersonTracker, UpdateDoesNotAllocate) {
  PersonTracker tr(default_config());
  std::mt19937 rng(5);
  std::vector<CameraReadings> frames;
  for (int k = 0; k < 30; ++k) {
    const double t = k * kFrame_s;
    frames.push_back(render(
        {0.0, 0.0, 0.0}, {{3.0, 1.5 - t}, {4.0, -1.5 + t}, {2.0, 0.5}, {4.5, 0.2 * t}}, {}, &rng));
  }
  ASSERT_TRUE(core::heap_monitor_active());
  const core::HeapRegion region;
  for (int k = 0; k < 30; ++k)
    tr.update(frames[static_cast<std::size_t>(k)], {0.0, 0.0, 0.0}, k * kFrame_s);
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_GE(tr.confirmed_count(), 3U);
}

// --- the local map with track_people ----------------------------------------------------

int occupied_within(const OccupancyGrid& g, double x_m, double y_m, double radius_m) {
  int n = 0;
  const double res = g.config().resolution_m;
  for (double dx = -radius_m; dx <= radius_m; dx += res)
    for (double dy = -radius_m; dy <= radius_m; dy += res)
      if (std::hypot(dx, dy) <= radius_m && g.occupied_at(x_m + dx, y_m + dy)) ++n;
  return n;
}

struct WalkResult {
  int occupied_at_person_after_confirm = 0;  // summed over frames
  int occupied_on_path_at_end = 0;
  bool post_occupied = false;
  std::uint32_t columns_cleared = 0;
};

WalkResult walk_through_map(bool track_people) {
  LocalMapConfig cfg = local_map_config_for(config::kDefaultRobot, false, 0.0);
  cfg.track_people = track_people;
  auto map = std::make_unique<LocalMap>(cfg);
  std::mt19937 rng(13);
  const Person post{3.5, 1.6};
  std::vector<Person> path;
  WalkResult out;
  for (int k = 0; k <= 25; ++k) {
    const double t = k * kFrame_s;
    const GridPose robot{0.0, 0.0, 0.0};
    const Person p{2.5, 1.2 - 1.2 * t};
    path.push_back(p);
    (void)map->update(render(robot, {p}, {post}, &rng), robot, t, 4.0, 0.0);
    if (k >= 4)
      out.occupied_at_person_after_confirm += occupied_within(map->grid(), p.x_m, p.y_m, 0.35);
  }
  for (const Person& p : path)
    out.occupied_on_path_at_end += occupied_within(map->grid(), p.x_m, p.y_m, 0.3);
  out.post_occupied = occupied_within(map->grid(), post.x_m, post.y_m, 0.15) > 0;
  out.columns_cleared = map->counters().person_columns_cleared;
  return out;
}

// A walker crossing 2.5 m ahead: without track_people the grid marks the person where it
// stands; with it, no cell near the person is occupied once the track is confirmed, none
// is left on the path at the end, and a static post beside the path is still mapped.
TEST(LocalMapPeople, WalkingPersonLeavesNoTrailWithTrackPeople) {
  const WalkResult off = walk_through_map(false);
  const WalkResult on = walk_through_map(true);
  EXPECT_GT(off.occupied_at_person_after_confirm, 20);
  EXPECT_TRUE(off.post_occupied);
  EXPECT_EQ(off.columns_cleared, 0U);
  EXPECT_EQ(on.occupied_at_person_after_confirm, 0);
  EXPECT_EQ(on.occupied_on_path_at_end, 0);
  EXPECT_TRUE(on.post_occupied);
  EXPECT_GT(on.columns_cleared, 100U);
}

TEST(LocalMapPeople, UpdateWithTrackPeopleDoesNotAllocate) {
  LocalMapConfig cfg = local_map_config_for(config::kDefaultRobot, true, 0.0);
  cfg.track_people = true;
  auto map = std::make_unique<LocalMap>(cfg);
  std::vector<CameraReadings> frames;
  for (int k = 0; k < 20; ++k)
    frames.push_back(render({0.0, 0.0, 0.0}, {{2.5, 1.0 - 0.1 * k}}, {{3.0, -1.0}}, nullptr));
  ASSERT_TRUE(core::heap_monitor_active());
  const core::HeapRegion region;
  for (int k = 0; k < 20; ++k)
    (void)map->update(frames[static_cast<std::size_t>(k)], {0.0, 0.0, 0.0}, k * kFrame_s, 4.0, 0.0);
  EXPECT_EQ(region.allocations(), 0U);
  EXPECT_EQ(map->tracker().confirmed_count(), 1U);
}

}  // namespace
}  // namespace parallax::mapping

namespace parallax::mapping {
namespace {

// track_people off (the default): a frame whose boxes are marked as people builds the very
// grid the same frame without kinds builds, cell for cell.
TEST(LocalMapPeople, DefaultIgnoresBoxKinds) {
  const LocalMapConfig cfg = local_map_config_for(config::kDefaultRobot, true, 0.0);
  ASSERT_FALSE(cfg.track_people);
  auto with_kinds = std::make_unique<LocalMap>(cfg);
  auto without = std::make_unique<LocalMap>(cfg);
  for (int k = 0; k < 10; ++k) {
    const double t = k * kFrame_s;
    const GridPose robot{0.05 * k, 0.0, 0.0};
    const CameraReadings r = render(robot, {{2.5, 1.0 - t}}, {{3.0, -1.0}}, nullptr);
    CameraReadings plain = r;
    plain.box_kind.fill(BoxKind::kObstacle);
    ASSERT_GT(r.box_count, 0U);
    (void)with_kinds->update(r, robot, t, 4.0, 0.0);
    (void)without->update(plain, robot, t, 4.0, 0.0);
  }
  std::vector<std::int8_t> a(kGridCells);
  std::vector<std::int8_t> b(kGridCells);
  ASSERT_TRUE(with_kinds->grid().copy_window_units(a));
  ASSERT_TRUE(without->grid().copy_window_units(b));
  EXPECT_EQ(a, b);
  EXPECT_GT(with_kinds->grid().occupied_cells(), 0);
  EXPECT_EQ(with_kinds->tracker().counters().frames, 0U);  // the tracker does not run
}

}  // namespace
}  // namespace parallax::mapping

namespace parallax::mapping {
namespace {

// The local map's tracker sees through the grid's camera even when the grid's is changed
// after local_map_config_for() (as the perception task sets the image width).
TEST(LocalMapPeople, TrackerUsesTheGridsCamera) {
  LocalMapConfig cfg = local_map_config_for(config::kDefaultRobot, false, 0.0);
  cfg.grid.image_width_px = 640;
  cfg.grid.mount_forward_m = 0.2;
  cfg.tracker.image_width_px = 100;
  auto map = std::make_unique<LocalMap>(cfg);
  EXPECT_EQ(map->tracker().config().image_width_px, 640);
  EXPECT_DOUBLE_EQ(map->tracker().config().mount_forward_m, 0.2);
  EXPECT_DOUBLE_EQ(map->tracker().config().hfov_rad, map->grid().config().hfov_rad);
}

}  // namespace
}  // namespace parallax::mapping

namespace parallax::mapping {
namespace {

// predict(): the position moves with the velocity, its covariance grows with the horizon,
// the track itself is unchanged; a NaN or negative horizon reads 0.
TEST(PersonTracker, PredictRollsATrackForward) {
  PersonTracker tr(default_config());
  std::mt19937 rng(21);
  for (int k = 0; k <= 12; ++k) {
    const double t = k * kFrame_s;
    tr.update(render({0.0, 0.0, 0.0}, {{3.0, 1.0 - 1.2 * t}}, {}, &rng), {0.0, 0.0, 0.0}, t);
  }
  ASSERT_EQ(tr.confirmed_count(), 1U);
  const Track t = tr.tracks()[0];
  double last_trace = -1.0;
  for (double h : {0.0, 0.5, 1.0, 2.0}) {
    const TrackPrediction p = tr.predict(t, h);
    EXPECT_NEAR(p.x_m, t.x_m() + t.vx_mps() * h, 1e-9);
    EXPECT_NEAR(p.y_m, t.y_m() + t.vy_mps() * h, 1e-9);
    EXPECT_GT(p.cov_m2.trace(), last_trace);
    last_trace = p.cov_m2.trace();
  }
  EXPECT_NEAR(tr.predict(t, 1.0).y_m, t.y_m() - 1.2, 0.25);  // it walks on at about 1.2 m/s
  EXPECT_DOUBLE_EQ(tr.predict(t, NAN).x_m, t.x_m());
  EXPECT_DOUBLE_EQ(tr.predict(t, -1.0).y_m, t.y_m());
  EXPECT_DOUBLE_EQ(tr.tracks()[0].x_m(), t.x_m());
}

}  // namespace
}  // namespace parallax::mapping
