// Per-box distances on synthetic layered pairs, the "no measurement" statuses, the sector
// fusion, and no allocation after init.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/perception/stereo/stereo_depth.hpp"
#include "tests/unit/stereo/synthetic_pair.hpp"

namespace parallax::perception {
namespace {

constexpr int kW = 320;
constexpr int kH = 240;

struct Scene {
  std::vector<std::uint8_t> left, right;
  [[nodiscard]] GreyView l() const { return GreyView{left.data(), kW, kH, kW}; }
  [[nodiscard]] GreyView r() const { return GreyView{right.data(), kW, kH, kW}; }
};

// Background at disparity 6 px; an object at `d_obj` over columns [x0, x1], rows [y0, y1].
Scene layered(double d_obj, int x0, int x1, int y0, int y1) {
  Scene s;
  test::Texture tex(21, 800, 400, 2.0);
  test::make_pair(
      tex, kW, kH,
      [=](int x, int y) { return (x >= x0 && x <= x1 && y >= y0 && y <= y1) ? d_obj : 6.0; },
      s.left, s.right);
  return s;
}

StereoCalibration calib() {
  return StereoCalibration::identity(config::StereoCamera{});
}

Detection box(float x0, float y0, float x1, float y1) {
  Detection d;
  d.x0 = x0;
  d.y0 = y0;
  d.x1 = x1;
  d.y1 = y1;
  d.score = 0.9F;
  return d;
}

TEST(BoxDepth, MeasuresALayeredObject) {
  const StereoCalibration c = calib();
  BoxDepthEstimator est;
  ASSERT_EQ(est.init(c), StereoStatus::kOk);
  for (double d : {5.0, 9.7, 18.25, 37.5}) {
    const Scene s = layered(d, 120, 200, 60, 200);
    const BoxDepth r = est.measure(s.l(), s.r(), box(120, 60, 200, 200));
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    EXPECT_NEAR(r.disparity_px, d, 0.1);
    const double z = c.fx_px * c.baseline_m / d;
    EXPECT_NEAR(r.distance_m, z, 0.01 * z);
    EXPECT_GT(r.inliers, 100);
  }
}

TEST(BoxDepth, LooseBoxStillFindsTheObject) {
  // The detector's box is 30 % wider than the object: background leaks into the interior.
  const StereoCalibration c = calib();
  BoxDepthEstimator est;
  ASSERT_EQ(est.init(c), StereoStatus::kOk);
  const Scene s = layered(20.0, 140, 180, 60, 200);
  const BoxDepth r = est.measure(s.l(), s.r(), box(128, 50, 192, 210));
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_NEAR(r.disparity_px, 20.0, 0.15);
}

TEST(BoxDepth, BadBoxesGiveNoMeasurement) {
  BoxDepthEstimator est;
  const Scene s = layered(10.0, 100, 200, 50, 150);
  EXPECT_EQ(est.measure(s.l(), s.r(), box(0, 0, 10, 10)).status, StereoStatus::kNotInitialised);
  ASSERT_EQ(est.init(calib()), StereoStatus::kOk);
  EXPECT_EQ(est.measure(s.l(), s.r(), box(50, 50, 50, 50)).status, StereoStatus::kEmptyBox);
  EXPECT_EQ(est.measure(s.l(), s.r(), box(50, 50, 52, 90)).status, StereoStatus::kEmptyBox);
  EXPECT_EQ(est.measure(s.l(), s.r(), box(400, 10, 450, 60)).status, StereoStatus::kOutsideImage);
  EXPECT_EQ(est.measure(s.l(), s.r(), box(-90, -50, -10, -5)).status, StereoStatus::kOutsideImage);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(est.measure(s.l(), s.r(), box(nan, 10, 50, 60)).status, StereoStatus::kBadInput);
  EXPECT_EQ(est.measure(GreyView{}, s.r(), box(10, 10, 50, 60)).status, StereoStatus::kBadInput);
  // Partly outside: clipped and measured.
  const BoxDepth part = est.measure(s.l(), s.r(), box(150, 40, 400, 160));
  EXPECT_TRUE(part.ok() || part.status == StereoStatus::kNoValidDisparity)
      << to_string(part.status);

  std::vector<std::uint8_t> flat(kW * kH, 90);
  const GreyView f{flat.data(), kW, kH, kW};
  const BoxDepth r = est.measure(f, f, box(100, 50, 200, 150));
  EXPECT_EQ(r.status, StereoStatus::kNoTexture);
  EXPECT_FALSE(r.ok());
}

TEST(StereoDepth, StagesDoNotAllocateAfterInit) {
  const StereoCalibration c = calib();
  const Scene s = layered(16.0, 40, 100, 60, 200);
  Rectifier rect;
  BoxDepthEstimator est;
  ObstacleBand band;
  ASSERT_EQ(rect.init(c), StereoStatus::kOk);
  ASSERT_EQ(est.init(c), StereoStatus::kOk);
  ASSERT_EQ(band.init(c), StereoStatus::kOk);
  GreyView l;
  GreyView r;
  BandResult br;
  ASSERT_EQ(rect.rectify(s.l(), s.r(), l, r), StereoStatus::kOk);
  std::uint64_t a_rect = 0;
  std::uint64_t a_box = 0;
  std::uint64_t a_band = 0;
  {
    const core::HeapRegion region;
    rect.rectify(s.l(), s.r(), l, r);
    a_rect = region.allocations();
  }
  {
    const core::HeapRegion region;
    (void)est.measure(l, r, box(40, 60, 100, 200));
    a_box = region.allocations();
  }
  {
    const core::HeapRegion region;
    band.compute(l, r, br);
    a_band = region.allocations();
  }
  EXPECT_EQ(a_rect, 0U);
  EXPECT_EQ(a_box, 0U);
  EXPECT_EQ(a_band, 0U);
}

TEST(StereoDepth, SectorsAndNoAllocationAfterInit) {
  const StereoCalibration c = calib();
  StereoDepth depth;
  ASSERT_EQ(depth.init(c), StereoStatus::kOk);
  const Scene s = layered(16.0, 40, 100, 60, 200);
  Detections dets;
  dets.items[0] = box(40, 60, 100, 200);
  dets.items[1] = box(500, 10, 600, 50);  // outside: no measurement, not in the sectors
  dets.count = 2;
  StereoFrameDepth frame;
  ASSERT_EQ(depth.process(s.l(), s.r(), dets, frame), StereoStatus::kOk);  // warm-up
  std::uint64_t allocs = 0;
  {
    const core::HeapRegion region;
    for (int i = 0; i < 3; ++i)
      depth.process(s.l(), s.r(), dets, frame);
    allocs = region.allocations();
  }
  EXPECT_TRUE(core::heap_monitor_active());
  EXPECT_EQ(allocs, 0U);
  ASSERT_EQ(frame.box_count, 2U);
  ASSERT_TRUE(frame.boxes[0].ok());
  EXPECT_EQ(frame.boxes[1].status, StereoStatus::kOutsideImage);
  EXPECT_EQ(frame.band.status, StereoStatus::kOk);

  control::StateConfig sc;
  control::SectorAccumulator acc(sc);
  accumulate_sectors(frame, dets, acc);
  const double z = c.fx_px * c.baseline_m / 16.0;
  EXPECT_NEAR(acc.distances().nearest_m[1], z, 0.02 * z);  // columns 40..100: sector 0 and 1
  depth.set_mode(DepthMode::kObjectsOnly);
  ASSERT_EQ(depth.process(s.l(), s.r(), dets, frame), StereoStatus::kOk);
  EXPECT_EQ(frame.band.status, StereoStatus::kNotInitialised);
  acc.clear();
  accumulate_sectors(frame, dets, acc);
  EXPECT_DOUBLE_EQ(acc.distances().nearest_m[4], sc.max_range_m);
}

}  // namespace
}  // namespace parallax::perception
