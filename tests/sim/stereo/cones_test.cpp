// The dense matcher on real images: Middlebury 2003 "Cones" (quarter size 450×375,
// ground truth disparity × 4 in disp_left.png, 0 = unknown). bad-2.0 = share of our valid
// pixels (where the truth is known) off by more than 2 px; density = valid / known.
// OpenCV's StereoBM and StereoSGBM (host only, one thread, 64 disparities) run on the same
// pair and are scored the same way, for comparison.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/perception/stereo/census_matcher.hpp"

namespace parallax::perception {
namespace {

struct Score {
  double density = 0.0;  // valid / known
  double bad2 = 0.0;     // bad / valid
  double ms = 0.0;
};

// disparity: float px, < 0 = invalid.
Score score(const cv::Mat& disparity, const cv::Mat& truth_x4) {
  int known = 0;
  int valid = 0;
  int bad = 0;
  for (int y = 0; y < truth_x4.rows; ++y) {
    for (int x = 0; x < truth_x4.cols; ++x) {
      const int g = truth_x4.at<std::uint8_t>(y, x);
      if (g == 0) continue;
      ++known;
      const float d = disparity.at<float>(y, x);
      if (!(d >= 0.0F)) continue;
      ++valid;
      if (std::fabs(d - static_cast<float>(g) / 4.0F) > 2.0F) ++bad;
    }
  }
  Score s;
  s.density = known > 0 ? static_cast<double>(valid) / known : 0.0;
  s.bad2 = valid > 0 ? static_cast<double>(bad) / valid : 1.0;
  return s;
}

template <typename F>
double best_ms(F&& f, int runs = 5) {
  double best = 1e30;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(
        best,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

Score opencv_score(cv::Ptr<cv::StereoMatcher> m, const cv::Mat& l, const cv::Mat& r,
                   const cv::Mat& g) {
  cv::Mat raw;
  const double ms = best_ms([&] { m->compute(l, r, raw); });
  cv::Mat d;
  raw.convertTo(d, CV_32F, 1.0 / 16.0);
  // OpenCV marks invalid pixels with (minDisparity − 1)·16 → −1 here.
  Score s = score(d, g);
  s.ms = ms;
  return s;
}

TEST(Cones, DenseMatcherVersusOpenCv) {
  const cv::Mat l = cv::imread(PARALLAX_CONES_DIR "/left.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread(PARALLAX_CONES_DIR "/right.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat g = cv::imread(PARALLAX_CONES_DIR "/disp_left.png", cv::IMREAD_GRAYSCALE);
  if (l.empty() || r.empty() || g.empty())
    GTEST_SKIP() << "Cones data not found at " PARALLAX_CONES_DIR;
  ASSERT_EQ(l.size(), r.size());
  ASSERT_EQ(l.size(), g.size());

  cv::setNumThreads(1);
  CensusMatcher m;
  MatcherConfig c;  // defaults: 64 candidates, 7×7 census, 7×7 window
  ASSERT_EQ(m.init(l.cols, c), StereoStatus::kOk);
  cv::Mat d(l.rows, l.cols, CV_32F);
  const GreyView lv{l.data, l.cols, l.rows, l.step};
  const GreyView rv{r.data, r.cols, r.rows, r.step};
  const DisparityView dv{reinterpret_cast<float*>(d.data), d.cols, d.rows, d.step / sizeof(float)};
  const PixelRect all{0, 0, l.cols - 1, l.rows - 1};
  StereoStatus st = StereoStatus::kNotInitialised;
  std::uint64_t allocs = 0;
  const double ms = best_ms([&] {
    const core::HeapRegion region;
    st = m.match(lv, rv, all, dv);
    allocs += region.allocations();
  });
  ASSERT_EQ(st, StereoStatus::kOk);
  EXPECT_EQ(allocs, 0U);
  Score mine = score(d, g);
  mine.ms = ms;

  // The same, with the search limited like OpenCV's (no results in the left 63 columns).
  MatcherConfig c2 = c;
  c2.search_left_border = false;
  ASSERT_EQ(m.reconfigure(c2), StereoStatus::kOk);
  ASSERT_EQ(m.match(lv, rv, all, dv), StereoStatus::kOk);
  const Score mine_strip = score(d, g);

  auto bm = cv::StereoBM::create(64, 15);
  const Score sbm = opencv_score(bm, l, r, g);
  auto sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM);
  const Score ssgbm = opencv_score(sgbm, l, r, g);

  std::printf(
      "Cones 450x375, 64 disparities, one thread (density = valid/known, bad-2.0 on valid):\n");
  std::printf("  parallax census        : density %5.1f %%  bad-2.0 %5.2f %%  %6.1f ms\n",
              100 * mine.density, 100 * mine.bad2, mine.ms);
  std::printf("  parallax, no left strip: density %5.1f %%  bad-2.0 %5.2f %%\n",
              100 * mine_strip.density, 100 * mine_strip.bad2);
  std::printf("  OpenCV StereoBM (15)   : density %5.1f %%  bad-2.0 %5.2f %%  %6.1f ms\n",
              100 * sbm.density, 100 * sbm.bad2, sbm.ms);
  std::printf("  OpenCV StereoSGBM (5)  : density %5.1f %%  bad-2.0 %5.2f %%  %6.1f ms\n",
              100 * ssgbm.density, 100 * ssgbm.bad2, ssgbm.ms);

  // The check: within 2 points of SGBM's bad-2.0 at no lower density.
  EXPECT_LE(mine.bad2, ssgbm.bad2 + 0.02);
  EXPECT_GE(mine.density, ssgbm.density);
  // And absolute bounds that fail if the matcher regresses (measured 3.6 % / 84.5 %).
  EXPECT_LE(mine.bad2, 0.045);
  EXPECT_GE(mine.density, 0.82);
}

}  // namespace
}  // namespace parallax::perception
