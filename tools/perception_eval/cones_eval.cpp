#include "tools/perception_eval/cones_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/perception/stereo/census_matcher.hpp"

namespace parallax::eval {

namespace {

// disparity: float px, < 0 = invalid.
MatcherScore score(const cv::Mat& disparity, const cv::Mat& truth_x4) {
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
  MatcherScore s;
  s.density = known > 0 ? static_cast<double>(valid) / known : 0.0;
  s.bad2 = valid > 0 ? static_cast<double>(bad) / valid : 1.0;
  return s;
}

template <typename F>
double best_ms(F&& f, int runs) {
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

MatcherScore opencv_score(const cv::Ptr<cv::StereoMatcher>& m, const cv::Mat& l, const cv::Mat& r,
                          const cv::Mat& g, int runs) {
  cv::Mat raw;
  const double ms = best_ms([&] { m->compute(l, r, raw); }, runs);
  cv::Mat d;
  raw.convertTo(d, CV_32F, 1.0 / 16.0);  // invalid: (minDisparity − 1)·16 → −1
  MatcherScore s = score(d, g);
  s.ms = ms;
  return s;
}

}  // namespace

ConesResult evaluate_cones(const std::string& dir, int runs) {
  ConesResult res;
  const cv::Mat l = cv::imread(dir + "/left.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread(dir + "/right.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat g = cv::imread(dir + "/disp_left.png", cv::IMREAD_GRAYSCALE);
  if (l.empty() || r.empty() || g.empty()) {
    res.error = "Cones data not found in '" + dir + "' (left.png, right.png, disp_left.png)";
    return res;
  }
  if (l.size() != r.size() || l.size() != g.size()) {
    res.error = "Cones images in '" + dir + "' differ in size";
    return res;
  }
  res.width_px = l.cols;
  res.height_px = l.rows;
  cv::setNumThreads(1);
  using perception::StereoStatus;
  perception::CensusMatcher m;
  perception::MatcherConfig c;  // 64 candidates, 7×7 census, 7×7 window
  if (m.init(l.cols, c) != StereoStatus::kOk) {
    res.error = "census matcher refused its configuration";
    return res;
  }
  cv::Mat d(l.rows, l.cols, CV_32F);
  const perception::GreyView lv{l.data, l.cols, l.rows, l.step};
  const perception::GreyView rv{r.data, r.cols, r.rows, r.step};
  const perception::DisparityView dv{reinterpret_cast<float*>(d.data), d.cols, d.rows,
                                     d.step / sizeof(float)};
  const perception::PixelRect all{0, 0, l.cols - 1, l.rows - 1};
  StereoStatus st = StereoStatus::kNotInitialised;
  const double ms = best_ms(
      [&] {
        const core::HeapRegion region;
        st = m.match(lv, rv, all, dv);
        res.ours_heap_allocs += region.allocations();
      },
      runs);
  if (st != StereoStatus::kOk) {
    res.error = "census matcher failed on Cones";
    return res;
  }
  res.ours = score(d, g);
  res.ours.ms = ms;
  perception::MatcherConfig c2 = c;
  c2.search_left_border = false;
  if (m.reconfigure(c2) == StereoStatus::kOk && m.match(lv, rv, all, dv) == StereoStatus::kOk) {
    res.ours_strip = score(d, g);
  }
  res.bm = opencv_score(cv::StereoBM::create(64, 15), l, r, g, runs);
  res.sgbm = opencv_score(cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2,
                                                 cv::StereoSGBM::MODE_SGBM),
                          l, r, g, runs);
  res.ok = true;
  return res;
}

}  // namespace parallax::eval
