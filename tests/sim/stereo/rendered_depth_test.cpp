// Stereo depth on the simulator's renderer: box distances of pillars, persons and crates
// at 0.5–5 m against the depth truth; the floor is not an obstacle; a wall ahead is seen;
// "fused" adds unlabelled obstacles that "objects only" (the paper) does not see.
// The detector is replaced by the renderer's ground-truth boxes (a perfect detector), so
// these numbers are the stereo stage's own error.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <utility>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/perception/stereo/stereo_depth.hpp"
#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::perception {
namespace {

using sim::ObstacleTruth;
using sim::RenderTarget;
using sim::World;

struct Frame {
  RenderTarget target;
  [[nodiscard]] GreyView left() const {
    return GreyView{target.left.data(), target.width_px, target.height_px,
                    static_cast<std::size_t>(target.width_px)};
  }
  [[nodiscard]] GreyView right() const {
    return GreyView{target.right.data(), target.width_px, target.height_px,
                    static_cast<std::size_t>(target.width_px)};
  }
};

Detection truth_box(const ObstacleTruth& o) {
  Detection d;
  d.x0 = static_cast<float>(o.box.x_min);
  d.y0 = static_cast<float>(o.box.y_min);
  d.x1 = static_cast<float>(o.box.x_max);
  d.y1 = static_cast<float>(o.box.y_max);
  d.score = 1.0F;
  d.class_id = static_cast<std::uint8_t>(o.kind);
  return d;
}

// Ground-truth distance "at the object": median depth of the object's own pixels inside
// the interior the estimator matched.
double truth_at_object(const RenderTarget& t, int id, const PixelRect& roi) {
  std::vector<float> z;
  for (int y = roi.y0; y <= roi.y1; ++y) {
    for (int x = roi.x0; x <= roi.x1; ++x) {
      if (t.instance[t.index(x, y)] == id) z.push_back(t.depth_m[t.index(x, y)]);
    }
  }
  if (z.empty()) return std::nan("");
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::floor(p * static_cast<double>(v.size()))));
  return v[i];
}

const cv::Mat& depth_band_mask(const StereoDepth& d) {
  return d.band().last_obstacle_mask();
}

const sim::Pose2d kRobot{1.0, 6.0, 0.0};  // facing +x; camera at x = 1.1
constexpr double kCamX = 1.1;

TEST(RenderedStereo, BoxDistancesOfObstaclesWithinBudget) {
  const StereoCalibration cal = StereoCalibration::identity(config::StereoCamera{});
  BoxDepthEstimator est;
  ASSERT_EQ(est.init(cal), StereoStatus::kOk);
  sim::StereoRenderer renderer;
  Frame f;
  std::vector<double> errors;
  int no_measurement = 0;
  double worst = 0.0;
  double total_ms = 0.0;
  int measured = 0;
  std::uint64_t frame = 0;
  for (int kind = 0; kind < 3; ++kind) {
    for (double z : {0.6, 0.8, 1.0, 1.3, 1.6, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0}) {
      for (double lateral : {-0.5, 0.0, 0.45}) {
        World w = sim::test::empty_room(12.0, 12.0, 1.0, 17 + frame);
        const double lat = lateral * std::min(1.0, z / 1.5);  // stay in the field of view
        const double x = kCamX + z;
        const double y = kRobot.y_m + lat;
        if (kind == 0) w.obstacles.push_back(sim::test::pillar(1, x + 0.15, y, 0.15, 1.2));
        if (kind == 1)
          w.obstacles.push_back(
              sim::test::person(1, x + 0.15, y, 3.14, {180, 40, 40}, {40, 40, 120}));
        if (kind == 2) w.obstacles.push_back(sim::test::crate(1, x + 0.25, y, 0.3, 0.25, 0.2, 0.5));
        renderer.render(w, kRobot, 0.0, frame++, f.target);
        const ObstacleTruth* o = f.target.find(1);
        ASSERT_NE(o, nullptr);
        const auto t0 = std::chrono::steady_clock::now();
        const BoxDepth r = est.measure(f.left(), f.right(), truth_box(*o));
        total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
        ++measured;
        const double truth = truth_at_object(f.target, 1, r.roi);
        if (!(truth >= 0.5 && truth <= 5.0)) continue;
        if (!r.ok()) {
          ++no_measurement;
          std::printf("no measurement: kind %d z %.1f lat %.2f: %s\n", kind, z, lat,
                      to_string(r.status));
          continue;
        }
        const double e = std::fabs(r.distance_m - truth) / truth;
        errors.push_back(e);
        if (e > worst) worst = e;
        if (e > 0.05) {
          std::printf("large error: kind %d z %.1f lat %.2f truth %.3f est %.3f (%.1f %%)\n", kind,
                      z, lat, truth, static_cast<double>(r.distance_m), 100 * e);
        }
      }
    }
  }
  ASSERT_GT(errors.size(), 80U);
  const double med = percentile(errors, 0.5);
  const double p95 = percentile(errors, 0.95);
  std::printf(
      "box distance error over %zu obstacles 0.5-5 m: median %.2f %%, p95 %.2f %%, max %.2f %%,"
      " no measurement %d; %.3f ms per box\n",
      errors.size(), 100 * med, 100 * p95, 100 * worst, no_measurement, total_ms / measured);
  EXPECT_LE(med, 0.03);
  EXPECT_LE(p95, 0.08);
  EXPECT_LE(no_measurement, 2);
}

// The simulated camera's identity calibration, a StereoDepth on it, a renderer and one
// frame: what the whole-frame tests below share.
class RenderedFrameDepth : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(depth.init(cal), StereoStatus::kOk); }

  // A 6 m × 12 m room, the eye `gap_m` in front of its far wall and looking at it.
  void render_wall_ahead(double gap_m) {
    const World w = sim::test::empty_room(6.0, 12.0, 1.0, 9);
    renderer.render(w, sim::Pose2d{6.0 - gap_m - 0.1, 6.0, 0.0}, 0.0, 1, f.target);
  }

  const StereoCalibration cal = StereoCalibration::identity(config::StereoCamera{});
  StereoDepth depth;
  sim::StereoRenderer renderer;
  Frame f;
};

TEST_F(RenderedFrameDepth, FloorIsNotAnObstacleInFusedMode) {
  Detections none;
  StereoFrameDepth out;
  int frames = 0;
  double ms = 0.0;
  for (double yaw : {0.0, 0.3, -0.4, 0.7}) {
    // Big empty room: the walls are ≥ 8 m away, beyond the band's range.
    const World w = sim::test::empty_room(20.0, 20.0, 1.0, 5);
    renderer.render(w, sim::Pose2d{4.0, 10.0, yaw}, 0.0, static_cast<std::uint64_t>(frames),
                    f.target);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(depth.process(f.left(), f.right(), none, out), StereoStatus::kOk);
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++frames;
    ASSERT_EQ(out.band.status, StereoStatus::kOk);
    control::StateConfig sc;
    control::SectorAccumulator acc(sc);
    accumulate_sectors(out, none, acc);
    for (std::size_t s = 0; s < control::kSectors; ++s) {
      EXPECT_GE(acc.distances().nearest_m[s], sc.max_range_m) << "yaw " << yaw << " sector " << s;
    }
    std::printf("floor yaw %.1f: obstacle px %d of %d valid (%d band px)\n", yaw,
                out.band.obstacle_px, out.band.valid_px, out.band.band_px);
    // Single pixels still pass the height test (about 1 % of the valid band pixels, far
    // floor near the horizon and far-wall mismatches); the column support rejects them.
    EXPECT_LT(out.band.obstacle_px, out.band.valid_px / 50 + 5);
    if (std::getenv("STEREO_DEBUG") != nullptr) {
      const cv::Mat& mk = depth_band_mask(depth);
      for (int y = 0; y < mk.rows; ++y) {
        int n = 0;
        for (int x = 0; x < mk.cols; ++x)
          n += mk.at<std::uint8_t>(y, x) != 0;
        if (n)
          std::printf("  row %d (full %d): %d obstacle px\n", y, out.band.top_row_px + 2 * y, n);
      }
    }
  }
  std::printf("fused frame (rectify + band, no boxes): %.2f ms\n", ms / frames);
}

TEST_F(RenderedFrameDepth, WallAheadIsReported) {
  Detections none;
  StereoFrameDepth out;
  for (double gap : {0.8, 1.9, 3.5}) {
    render_wall_ahead(gap);
    ASSERT_EQ(depth.process(f.left(), f.right(), none, out), StereoStatus::kOk);
    int seen = 0;
    std::vector<double> errs;
    for (int c = 0; c < out.band.columns; ++c) {
      const float z = out.band.nearest_m[static_cast<std::size_t>(c)];
      if (z <= 0.0F) continue;
      ++seen;
      errs.push_back(std::fabs(z - gap) / gap);
    }
    ASSERT_GT(seen, out.band.columns * 8 / 10) << "gap " << gap;
    const double med = percentile(errs, 0.5);
    std::printf("wall at %.1f m: %d of %d columns, median error %.2f %%, p95 %.2f %%\n", gap, seen,
                out.band.columns, 100 * med, 100 * percentile(errs, 0.95));
    EXPECT_LT(med, 0.05);
    control::StateConfig sc;
    control::SectorAccumulator acc(sc);
    accumulate_sectors(out, none, acc);
    for (std::size_t s = 0; s < control::kSectors; ++s) {
      EXPECT_NEAR(acc.distances().nearest_m[s], gap, 0.12 * gap) << "sector " << s;
    }
  }
}

// Nearer than the half-resolution band reaches (64 px ≙ 0.43 m): only the quarter-resolution
// near band measures the wall; without it the sectors read it far too far or free.
TEST_F(RenderedFrameDepth, NearWallIsReportedByTheNearBand) {
  StereoDepthConfig no_near;
  no_near.use_near_band = false;
  StereoDepth half_only;
  ASSERT_EQ(half_only.init(cal, no_near), StereoStatus::kOk);
  Detections none;
  StereoFrameDepth out;
  for (double gap : {0.24, 0.32, 0.40}) {
    render_wall_ahead(gap);
    ASSERT_EQ(depth.process(f.left(), f.right(), none, out), StereoStatus::kOk);
    ASSERT_EQ(out.near_band.status, StereoStatus::kOk);
    std::vector<double> errs;
    for (int c = 0; c < out.near_band.columns; ++c) {
      const float z = out.near_band.nearest_m[static_cast<std::size_t>(c)];
      if (z > 0.0F) errs.push_back(std::fabs(z - gap) / gap);
    }
    std::printf("wall at %.2f m: near band %zu of %d columns, median error %.2f %%, p95 %.2f %%\n",
                gap, errs.size(), out.near_band.columns, 100 * percentile(errs, 0.5),
                100 * percentile(errs, 0.95));
    // Columns u < d at the left border have no match in the right image (half-occluded).
    const double d_near_px = cal.fx_px * cal.baseline_m / gap / out.near_band.scale;
    const int matchable = out.near_band.columns - static_cast<int>(std::ceil(d_near_px));
    ASSERT_GT(static_cast<int>(errs.size()), matchable * 8 / 10) << "gap " << gap;
    EXPECT_LT(percentile(errs, 0.5), 0.05);
    // Sector 0 (the left fifth, 64 px) lies wholly in the half-occluded border at these
    // distances: the state builder's other four sectors must hold the wall.
    control::StateConfig sc;
    control::SectorAccumulator acc(sc);
    accumulate_sectors(out, none, acc);
    for (std::size_t s = 1; s < control::kSectors; ++s) {
      EXPECT_NEAR(acc.distances().nearest_m[s], gap, 0.12 * gap)
          << "gap " << gap << " sector " << s;
    }
    StereoFrameDepth half;
    ASSERT_EQ(half_only.process(f.left(), f.right(), none, half), StereoStatus::kOk);
    EXPECT_EQ(half.near_band.status, StereoStatus::kNotInitialised);
    control::SectorAccumulator acc_half(sc);
    accumulate_sectors(half, none, acc_half);
    int wrong = 0;
    for (std::size_t s = 1; s < control::kSectors; ++s) {
      wrong += acc_half.distances().nearest_m[s] > 1.12 * gap ? 1 : 0;
    }
    EXPECT_GT(wrong, 0) << "gap " << gap << ": the half-resolution band alone measured it";
  }
}

TEST_F(RenderedFrameDepth, FusedSeesUnlabelledObstaclesObjectsOnlyDoesNot) {
  World w = sim::test::empty_room(20.0, 12.0, 1.0, 4);
  w.obstacles.push_back(sim::test::pillar(1, kCamX + 2.0, 6.0 + 0.9, 0.15, 1.2));  // detected, left
  w.obstacles.push_back(
      sim::test::crate(2, kCamX + 1.5, 6.0 - 0.6, 0.0, 0.2, 0.2, 0.4));  // not, right
  renderer.render(w, kRobot, 0.0, 3, f.target);
  Detections dets;
  dets.items[0] = truth_box(*f.target.find(1));
  dets.count = 1;
  const ObstacleTruth* crate = f.target.find(2);
  ASSERT_NE(crate, nullptr);
  control::StateConfig sc;
  control::SectorAccumulator acc(sc);
  StereoFrameDepth out;

  depth.set_mode(DepthMode::kObjectsOnly);
  ASSERT_EQ(depth.process(f.left(), f.right(), dets, out), StereoStatus::kOk);
  ASSERT_TRUE(out.boxes[0].ok());
  accumulate_sectors(out, dets, acc);
  const std::size_t crate_sector = acc.sector_of(0.5 * (crate->box.x_min + crate->box.x_max));
  const std::size_t pillar_sector = acc.sector_of(0.5 * (dets.items[0].x0 + dets.items[0].x1));
  ASSERT_NE(crate_sector, pillar_sector);
  EXPECT_DOUBLE_EQ(acc.distances().nearest_m[crate_sector], sc.max_range_m);
  const double pillar_objects = acc.distances().nearest_m[pillar_sector];

  depth.set_mode(DepthMode::kFused);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(depth.process(f.left(), f.right(), dets, out), StereoStatus::kOk);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  acc.clear();
  accumulate_sectors(out, dets, acc);
  const double crate_truth = crate->nearest_depth_m;
  std::printf(
      "fused: crate sector %.2f m (truth nearest %.2f), pillar sector %.2f m (objects-only %.2f);"
      " frame %.2f ms\n",
      acc.distances().nearest_m[crate_sector], crate_truth,
      acc.distances().nearest_m[pillar_sector], pillar_objects, ms);
  EXPECT_NEAR(acc.distances().nearest_m[crate_sector], crate_truth, 0.1 * crate_truth);
  EXPECT_LE(acc.distances().nearest_m[pillar_sector], pillar_objects + 1e-9);

  // No allocation per frame, with the renderer's frame already in memory.
  const core::HeapRegion region;
  depth.process(f.left(), f.right(), dets, out);
  EXPECT_EQ(region.allocations(), 0U);
}

// FramePipeline's path: the pair rectified once, then the boxes and the bands as two halves,
// the bands on another thread (the perception task's band helper). Bit for bit what
// process() gives on the raw pair (the simulated camera's identity rectification).
TEST_F(RenderedFrameDepth, BandsOnAnotherThreadGiveWhatProcessGives) {
  World w = sim::test::empty_room(20.0, 12.0, 1.0, 4);
  w.obstacles.push_back(sim::test::pillar(1, kCamX + 2.0, 6.0 + 0.9, 0.15, 1.2));
  w.obstacles.push_back(sim::test::crate(2, kCamX + 0.6, 6.0 - 0.3, 0.0, 0.2, 0.2, 0.4));
  renderer.render(w, kRobot, 0.0, 3, f.target);
  Detections dets;
  dets.items[0] = truth_box(*f.target.find(1));
  dets.count = 1;
  StereoFrameDepth whole;
  ASSERT_EQ(depth.process(f.left(), f.right(), dets, whole), StereoStatus::kOk);
  ASSERT_TRUE(whole.boxes[0].ok());
  ASSERT_EQ(whole.band.status, StereoStatus::kOk);
  ASSERT_EQ(whole.near_band.status, StereoStatus::kOk);

  StereoDepth split;
  ASSERT_EQ(split.init(cal), StereoStatus::kOk);
  StereoFrameDepth halves;
  ASSERT_EQ(split.begin_rectified(f.left(), f.right(), halves), StereoStatus::kOk);
  std::thread bands([&] { split.measure_bands(halves); });
  split.measure_boxes(dets, halves);
  bands.join();

  ASSERT_EQ(halves.box_count, whole.box_count);
  EXPECT_EQ(halves.boxes[0].distance_m, whole.boxes[0].distance_m);
  EXPECT_EQ(halves.boxes[0].status, whole.boxes[0].status);
  for (const auto& [a, b] :
       {std::pair{&halves.band, &whole.band}, std::pair{&halves.near_band, &whole.near_band}}) {
    ASSERT_EQ(a->status, b->status);
    ASSERT_EQ(a->columns, b->columns);
    int obstacles = 0;
    for (int c = 0; c < b->columns; ++c) {
      const auto i = static_cast<std::size_t>(c);
      EXPECT_EQ(a->nearest_m[i], b->nearest_m[i]) << "column " << c;
      obstacles += b->nearest_m[i] > 0.0F ? 1 : 0;
    }
    EXPECT_GT(obstacles, 0);  // the comparison saw obstacles, not only empty columns
  }

  // A pair of the wrong size is refused, and then neither half measures anything.
  const GreyView small{f.target.left.data(), 32, 32, 32};
  EXPECT_EQ(split.begin_rectified(small, small, halves), StereoStatus::kBadInput);
  split.measure_boxes(dets, halves);
  split.measure_bands(halves);
  EXPECT_EQ(halves.box_count, 0U);
  EXPECT_NE(halves.band.status, StereoStatus::kOk);
}

// A wide crate partly hidden behind a nearer pillar: measured alone, the crate's box can
// report the pillar (the nearest strong cluster in its interior); measured with the frame's
// boxes (StereoDepth::process, nearest first, the pillar's pixels removed) it gets its own
// distance, or kOccluded when too little of it is left, never the pillar's.
TEST_F(RenderedFrameDepth, PartlyOccludedObjectGetsItsOwnDistanceOrIsFlagged) {
  int own = 0;
  int flagged = 0;
  int alone_wrong = 0;
  std::uint64_t frame = 40;
  for (double lateral : {0.0, 0.2, 0.35, 0.5}) {
    for (double far_z : {2.0, 2.5, 3.5}) {
      World w = sim::test::empty_room(20.0, 12.0, 1.0, 11 + frame);
      w.obstacles.push_back(sim::test::pillar(1, kCamX + 1.2, 6.0, 0.15, 1.2));
      w.obstacles.push_back(
          sim::test::crate(2, kCamX + far_z + 0.2, 6.0 + lateral, 0.0, 0.2, 0.5, 0.5));
      renderer.render(w, kRobot, 0.0, frame++, f.target);
      const ObstacleTruth* pillar = f.target.find(1);
      const ObstacleTruth* crate = f.target.find(2);
      ASSERT_NE(pillar, nullptr);
      ASSERT_NE(crate, nullptr);
      Detections dets;
      dets.items[0] = truth_box(*crate);  // the farther one first in the list
      dets.items[1] = truth_box(*pillar);
      dets.count = 2;
      StereoFrameDepth out;
      depth.set_mode(DepthMode::kObjectsOnly);
      ASSERT_EQ(depth.process(f.left(), f.right(), dets, out), StereoStatus::kOk);
      ASSERT_TRUE(out.boxes[1].ok());
      const double pillar_z = out.boxes[1].distance_m;
      BoxDepthEstimator single;
      ASSERT_EQ(single.init(cal), StereoStatus::kOk);
      const BoxDepth a = single.measure(f.left(), f.right(), dets.items[0]);
      if (a.ok() && std::fabs(a.distance_m - pillar_z) < 0.05 * pillar_z) ++alone_wrong;
      const BoxDepth& r = out.boxes[0];
      std::printf(
          "crate %.0f %% visible at %.1f m, lateral %.2f: alone %s %.2f m, frame %s %.2f m "
          "(kept %.2f, lower bound %.2f m)\n",
          100 * crate->visible_fraction, far_z, lateral, to_string(a.status),
          static_cast<double>(a.distance_m), to_string(r.status), static_cast<double>(r.distance_m),
          static_cast<double>(r.visible_fraction), static_cast<double>(r.occluder_m));
      if (r.occluded()) {
        ++flagged;
        EXPECT_NEAR(r.occluder_m, pillar_z, 1e-6);
        continue;
      }
      if (!r.ok()) continue;  // no measurement for another reason (too small, no matches)
      const double truth = truth_at_object(f.target, 2, r.roi);
      EXPECT_NEAR(r.distance_m, truth, 0.08 * truth) << "lateral " << lateral << " z " << far_z;
      ++own;
    }
  }
  std::printf("occluded crate: %d own distance, %d flagged; alone %d got the pillar's\n", own,
              flagged, alone_wrong);
  EXPECT_GE(own, 4);
  EXPECT_GE(alone_wrong, 2);  // the scene does exercise the failure the masking fixes
}

}  // namespace
}  // namespace parallax::perception
