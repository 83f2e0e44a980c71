// Occlusion between detected boxes: the nearest-first order, the occluders' claims on a
// disparity map, and the per-box distance of a partly / mostly hidden object on synthetic
// layered pairs (without masking it gets the occluder's distance).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/perception/stereo/box_occlusion.hpp"
#include "firmware/perception/stereo/stereo_depth.hpp"
#include "tests/unit/stereo/synthetic_pair.hpp"

namespace parallax::perception {
namespace {

constexpr int kW = 320;
constexpr int kH = 240;

Detection box(float x0, float y0, float x1, float y1) {
  Detection d;
  d.x0 = x0;
  d.y0 = y0;
  d.x1 = x1;
  d.y1 = y1;
  d.score = 0.9F;
  return d;
}

Detections list(std::initializer_list<Detection> items) {
  Detections d;
  for (const Detection& it : items)
    d.items[d.count++] = it;
  return d;
}

TEST(OcclusionOrder, LowestBottomEdgeFirstThenLargerThenIndex) {
  const Detections d = list({
      box(10, 10, 50, 100),    // 0: bottom 100
      box(60, 20, 90, 180),    // 1: bottom 180 (nearest)
      box(100, 50, 120, 100),  // 2: bottom 100, smaller than 0
      box(130, 0, 200, 100),   // 3: bottom 100, largest of the three
      box(0, 0, 10, 100),      // 4: bottom 100, same area as 2? no: 10x100 = 1000 < 2
  });
  std::array<std::uint8_t, kMaxDetections> order{};
  ASSERT_EQ(occlusion_order(d, order), 5U);
  EXPECT_EQ(order[0], 1);
  EXPECT_EQ(order[1], 3);
  EXPECT_EQ(order[2], 0);
  EXPECT_EQ(order[3], 2);
  EXPECT_EQ(order[4], 4);
  // Identical boxes: by index.
  const Detections same = list({box(5, 5, 20, 20), box(5, 5, 20, 20), box(5, 5, 20, 20)});
  ASSERT_EQ(occlusion_order(same, order), 3U);
  EXPECT_EQ(order[0], 0);
  EXPECT_EQ(order[1], 1);
  EXPECT_EQ(order[2], 2);
}

TEST(OcclusionOrder, NonFiniteBoxesGoLastAndCountIsCapped) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Detections d = list({box(nan, 0, 10, 10), box(0, 0, 10, 50), box(0, 0, 10, 80)});
  std::array<std::uint8_t, kMaxDetections> order{};
  ASSERT_EQ(occlusion_order(d, order), 3U);
  EXPECT_EQ(order[0], 2);
  EXPECT_EQ(order[1], 1);
  EXPECT_EQ(order[2], 0);
  Detections many;
  many.count = kMaxDetections + 5;  // a corrupt count is capped, never read past the array
  EXPECT_EQ(occlusion_order(many, order), kMaxDetections);
}

TEST(Occluder, GrownClippedBoxAndDisparityClaim) {
  const Occluder o =
      make_occluder(box(10.4F, 20.6F, 50.2F, 239.0F), true, 20.0F, 1.37F, 4, 0.10F, 1.0F, kW, kH);
  EXPECT_EQ(o.rect.x0, 6);
  EXPECT_EQ(o.rect.y0, 16);
  EXPECT_EQ(o.rect.x1, 55);
  EXPECT_EQ(o.rect.y1, kH - 1);                // clipped
  EXPECT_FLOAT_EQ(o.min_disparity_px, 18.0F);  // 20 − max(1, 0.1·20)
  EXPECT_FLOAT_EQ(o.distance_m, 1.37F);
  // Small disparities: the pixel tolerance wins, but the claim never reaches 0.
  EXPECT_FLOAT_EQ(
      make_occluder(box(0, 0, 9, 9), true, 5.0F, 5.5F, 0, 0.1F, 1.0F, kW, kH).min_disparity_px,
      4.0F);
  EXPECT_FLOAT_EQ(
      make_occluder(box(0, 0, 9, 9), true, 1.2F, 23.F, 0, 0.1F, 1.0F, kW, kH).min_disparity_px,
      0.6F);
  // Without a measurement: claims the whole box.
  const Occluder u = make_occluder(box(0, 0, 9, 9), false, 0.0F, 0.0F, 0, 0.1F, 1.0F, kW, kH);
  EXPECT_FALSE(u.rect.empty());
  EXPECT_LE(u.min_disparity_px, 0.0F);
  EXPECT_FLOAT_EQ(u.distance_m, 0.0F);
  // Outside the image or non-finite: claims nothing.
  EXPECT_TRUE(make_occluder(box(400, 0, 450, 9), true, 5, 5, 4, 0.1F, 1, kW, kH).rect.empty());
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(make_occluder(box(0, 0, inf, 9), true, 5, 5, 4, 0.1F, 1, kW, kH).rect.empty());
}

TEST(MaskOccluded, RemovesOnlyClaimedValidPixels) {
  // A 20×10 map covering left-image x 100..119, y 50..59: disparity 10 on the left half,
  // 20 on the right half, one invalid pixel.
  std::vector<float> m(20 * 10);
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 20; ++x)
      m[(static_cast<std::size_t>(y) * 20) + static_cast<std::size_t>(x)] = x < 10 ? 10.0F : 20.0F;
  }
  m[15] = kNoDisparity;
  const DisparityView dv{m.data(), 20, 10, 20};
  const PixelRect roi{100, 50, 119, 59};
  std::array<Occluder, 2> occ{};
  occ[0].rect = PixelRect{105, 0, 200, 54};  // x 105..119, y 50..54 of the map
  occ[0].min_disparity_px = 18.0F;           // claims the 20 px, keeps the 10 px
  occ[0].distance_m = 1.37F;
  occ[1].rect = PixelRect{100, 0, 110, 300};  // unmeasured: x 100..110, whatever it holds
  const MaskResult r = mask_occluded(dv, roi, std::span<const Occluder>(occ.data(), 1));
  EXPECT_EQ(r.masked_px, 10 * 5 - 1);  // x 110..119 × y 50..54, minus the invalid one
  EXPECT_FLOAT_EQ(r.nearest_m, 1.37F);
  EXPECT_FALSE(r.by_unmeasured);
  int invalid = 0;
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 20; ++x) {
      const float v = m[(static_cast<std::size_t>(y) * 20) + static_cast<std::size_t>(x)];
      const bool claimed = x >= 10 && y < 5;
      if (claimed || (x == 15 && y == 0)) {
        EXPECT_EQ(v, kNoDisparity) << x << "," << y;
        ++invalid;
      } else {
        EXPECT_NE(v, kNoDisparity) << x << "," << y;
      }
    }
  }
  EXPECT_EQ(invalid, 50);
  const MaskResult r2 = mask_occluded(dv, roi, std::span<const Occluder>(occ.data() + 1, 1));
  EXPECT_EQ(r2.masked_px, 11 * 10 - 5);  // x 100..110, all rows; x 110 rows 0..4 already gone
  EXPECT_TRUE(r2.by_unmeasured);
  EXPECT_FLOAT_EQ(r2.nearest_m, 0.0F);
  // Nothing to do: no occluders, or none overlapping.
  EXPECT_EQ(mask_occluded(dv, roi, {}).masked_px, 0);
  Occluder far;
  far.rect = PixelRect{0, 100, 319, 239};
  EXPECT_EQ(mask_occluded(dv, roi, std::span<const Occluder>(&far, 1)).masked_px, 0);
}

// Background at disparity 6; a far object B (disparity 10) over columns 100..220, rows
// 40..200; a near object A (disparity 20) in front over [ax0, ax1] × [90, 230].
struct TwoObjects {
  std::vector<std::uint8_t> left, right;
  Detection a, b;
  [[nodiscard]] GreyView l() const { return GreyView{left.data(), kW, kH, kW}; }
  [[nodiscard]] GreyView r() const { return GreyView{right.data(), kW, kH, kW}; }
};

TwoObjects two_objects(int ax0, int ax1) {
  TwoObjects s;
  test::Texture tex(33, 800, 400, 2.0);
  test::make_pair(
      tex, kW, kH,
      [=](int x, int y) {
        if (x >= ax0 && x <= ax1 && y >= 90 && y <= 230) return 20.0;
        if (x >= 100 && x <= 220 && y >= 40 && y <= 200) return 10.0;
        return 6.0;
      },
      s.left, s.right);
  s.a = box(static_cast<float>(ax0), 90, static_cast<float>(ax1), 230);
  s.b = box(100, 40, 220, 200);  // B's visible pixels span its whole rectangle here
  return s;
}

TEST(BoxDepthOcclusion, PartlyHiddenObjectGetsItsOwnDistance) {
  const StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  BoxDepthEstimator est;
  ASSERT_EQ(est.init(c), StereoStatus::kOk);
  const TwoObjects s = two_objects(80, 165);
  // Alone, half of B's interior shows A: the nearest strong peak is A's.
  const BoxDepth alone = est.measure(s.l(), s.r(), s.b);
  ASSERT_TRUE(alone.ok()) << to_string(alone.status);
  EXPECT_NEAR(alone.disparity_px, 20.0, 0.3);

  // B listed first: the order, not the list, decides who masks whom.
  const Detections dets = list({s.b, s.a});
  std::array<BoxDepth, kMaxDetections> out{};
  ASSERT_EQ(est.measure_frame(s.l(), s.r(), dets, out), 2U);
  ASSERT_TRUE(out[1].ok()) << to_string(out[1].status);
  EXPECT_NEAR(out[1].disparity_px, 20.0, 0.15);
  EXPECT_EQ(out[1].occluded_px, 0);  // nothing is nearer than A
  EXPECT_FLOAT_EQ(out[1].visible_fraction, 1.0F);
  ASSERT_TRUE(out[0].ok()) << to_string(out[0].status) << " " << out[0].visible_fraction;
  EXPECT_NEAR(out[0].disparity_px, 10.0, 0.15);
  EXPECT_TRUE(out[0].partly_occluded());
  EXPECT_GT(out[0].visible_fraction, 0.4F);
  EXPECT_LT(out[0].visible_fraction, 0.75F);
  EXPECT_NEAR(out[0].occluder_m, out[1].distance_m, 1e-6);
  const double zb = c.fx_px * c.baseline_m / 10.0;
  EXPECT_NEAR(out[0].distance_m, zb, 0.015 * zb);

  // Bit-exact repeat, and the same per-box results whatever the list order.
  std::array<BoxDepth, kMaxDetections> again{};
  est.measure_frame(s.l(), s.r(), list({s.a, s.b}), again);
  EXPECT_EQ(again[0].disparity_px, out[1].disparity_px);
  EXPECT_EQ(again[1].disparity_px, out[0].disparity_px);
  EXPECT_EQ(again[1].occluded_px, out[0].occluded_px);
}

void expect_same(const std::array<BoxDepth, kMaxDetections>& a,
                 const std::array<BoxDepth, kMaxDetections>& b, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a[i].status, b[i].status);
    EXPECT_EQ(a[i].disparity_px, b[i].disparity_px);
    EXPECT_EQ(a[i].distance_m, b[i].distance_m);
    EXPECT_EQ(a[i].valid_px, b[i].valid_px);
    EXPECT_EQ(a[i].occluded_px, b[i].occluded_px);
    EXPECT_EQ(a[i].inliers, b[i].inliers);
  }
}

// The matching shared by two threads (begin_frame, match_next on workers 0 and 1,
// finish_frame) gives measure_frame's results: every box matched by the second worker's
// matcher alone, and both workers at once on two threads; the occlusion between the two
// objects depends on the nearer one's result, so finish_frame's order matters too.
TEST(BoxDepthOcclusion, MatchingSharedByTwoWorkersGivesTheSameResults) {
  const StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  BoxDepthEstimator est;
  ASSERT_EQ(est.init(c), StereoStatus::kOk);
  const TwoObjects s = two_objects(80, 165);
  Detections dets = list({s.b, s.a, box(0, 0, 60, 60), box(230, 100, 300, 220)});
  std::array<BoxDepth, kMaxDetections> whole{};
  const std::size_t n = est.measure_frame(s.l(), s.r(), dets, whole);
  ASSERT_EQ(n, 4U);
  ASSERT_TRUE(whole[0].partly_occluded()) << "the case must exercise the occlusion";

  std::array<BoxDepth, kMaxDetections> by_helper{};
  ASSERT_EQ(est.begin_frame(s.l(), s.r(), dets), n);
  std::size_t claimed = 0;
  while (est.match_next(1))
    ++claimed;
  EXPECT_EQ(claimed, n);
  EXPECT_FALSE(est.match_next(0)) << "nothing left for the other worker";
  EXPECT_FALSE(est.match_next(2)) << "no third worker";
  ASSERT_EQ(est.finish_frame(by_helper), n);
  expect_same(whole, by_helper, n);

  for (int round = 0; round < 20; ++round) {
    std::array<BoxDepth, kMaxDetections> shared{};
    est.begin_frame(s.l(), s.r(), dets);
    std::size_t on_thread = 0;
    std::thread helper([&] {
      while (est.match_next(1))
        ++on_thread;
    });
    std::size_t here = 0;
    while (est.match_next(0))
      ++here;
    helper.join();
    EXPECT_EQ(here + on_thread, n);
    ASSERT_EQ(est.finish_frame(shared), n);
    expect_same(whole, shared, n);
  }
  std::array<BoxDepth, kMaxDetections> none{};
  EXPECT_EQ(est.finish_frame(none), 0U) << "finish without begin measures nothing";
}

TEST(BoxDepthOcclusion, MostlyHiddenObjectIsFlaggedNotGivenTheOccludersDistance) {
  const StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  BoxDepthEstimator est;
  ASSERT_EQ(est.init(c), StereoStatus::kOk);
  const TwoObjects s = two_objects(80, 210);  // A covers B's interior below row 90
  const Detections dets = list({s.b, s.a});
  std::array<BoxDepth, kMaxDetections> out{};
  ASSERT_EQ(est.measure_frame(s.l(), s.r(), dets, out), 2U);
  ASSERT_TRUE(out[1].ok());
  EXPECT_EQ(out[0].status, StereoStatus::kOccluded);
  EXPECT_TRUE(out[0].occluded());
  EXPECT_FALSE(out[0].ok());
  EXPECT_LT(out[0].visible_fraction, 0.4F);
  EXPECT_NEAR(out[0].occluder_m, out[1].distance_m, 1e-6);  // lower bound of B's distance
  EXPECT_STREQ(to_string(StereoStatus::kOccluded), "occluded");

  // The state builder: the occluded box adds nothing, the occluder holds its sectors.
  StereoFrameDepth frame;
  frame.boxes = out;
  frame.box_count = 2;
  frame.mode = DepthMode::kObjectsOnly;
  control::StateConfig sc;
  control::SectorAccumulator acc(sc);
  accumulate_sectors(frame, dets, acc);
  control::SectorAccumulator only_a(sc);
  only_a.add(static_cast<double>(s.a.x0), static_cast<double>(s.a.x1),
             static_cast<double>(out[1].distance_m));
  for (std::size_t i = 0; i < acc.distances().nearest_m.size(); ++i)
    EXPECT_DOUBLE_EQ(acc.distances().nearest_m[i], only_a.distances().nearest_m[i]) << i;
}

TEST(BoxDepthOcclusion, UnmeasuredNearerBoxClaimsItsWholeBox) {
  const StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  BoxDepthEstimator est;
  ASSERT_EQ(est.init(c), StereoStatus::kOk);
  const TwoObjects s = two_objects(80, 160);
  std::array<Occluder, 1> occ{};
  occ[0] = make_occluder(s.a, false, 0.0F, 0.0F, 4, 0.1F, 1.0F, kW, kH);
  const BoxDepth r = est.measure(s.l(), s.r(), s.b, occ);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_NEAR(r.disparity_px, 10.0, 0.15);
  EXPECT_FLOAT_EQ(r.occluder_m, 0.0F);  // no measured occluder, no lower bound
  EXPECT_GT(r.occluded_px, 0);
}

TEST(BoxDepthOcclusion, FrameMeasurementDoesNotAllocate) {
  const StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  StereoDepth depth;
  ASSERT_EQ(depth.init(c), StereoStatus::kOk);
  depth.set_mode(DepthMode::kObjectsOnly);
  const TwoObjects s = two_objects(80, 160);
  Detections dets = list({s.b, s.a});
  for (int i = 0; i < 20; ++i)  // many overlapping boxes: every one an occluder of the next
    dets.items[dets.count++] = box(static_cast<float>(5 * i), 30, static_cast<float>(5 * i + 60),
                                   static_cast<float>(100 + 5 * i));
  StereoFrameDepth frame;
  ASSERT_EQ(depth.process(s.l(), s.r(), dets, frame), StereoStatus::kOk);
  std::uint64_t allocs = 0;
  {
    const core::HeapRegion region;
    depth.process(s.l(), s.r(), dets, frame);
    allocs = region.allocations();
  }
  EXPECT_EQ(allocs, 0U);
  ASSERT_EQ(frame.box_count, dets.count);
  ASSERT_TRUE(frame.boxes[1].ok());
  EXPECT_NEAR(frame.boxes[1].disparity_px, 20.0, 0.15);
}

}  // namespace
}  // namespace parallax::perception
