#include "tools/dqn/plots.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_hal/world/map_image.hpp"

namespace parallax::dqn {

std::string write_reward_plot(const std::vector<double>& r, int window, const std::string& title,
                              const std::string& path) {
  if (r.empty()) return "no episodes to plot";
  const int w = 1000, h = 500, l = 70, b = 50, t = 40, rt = 20;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> roll(r.size());
  double acc = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    acc += r[i];
    if (i >= static_cast<std::size_t>(window)) acc -= r[i - static_cast<std::size_t>(window)];
    roll[i] =
        acc / static_cast<double>(std::min<std::size_t>(i + 1, static_cast<std::size_t>(window)));
  }
  const auto [mn_it, mx_it] = std::minmax_element(r.begin(), r.end());
  const double lo = *mn_it, hi = std::max(*mx_it, lo + 1.0);
  auto px = [&](std::size_t i, double v) {
    const double x = l + (w - l - rt) * static_cast<double>(i) /
                             std::max<double>(1.0, static_cast<double>(r.size() - 1));
    const double y = t + (h - t - b) * (1.0 - (v - lo) / (hi - lo));
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  cv::rectangle(img, {l, t}, {w - rt, h - b}, cv::Scalar(0, 0, 0));
  if (lo < 0 && hi > 0) cv::line(img, px(0, 0), px(r.size() - 1, 0), cv::Scalar(200, 200, 200));
  for (std::size_t i = 1; i < r.size(); ++i)
    cv::line(img, px(i - 1, r[i - 1]), px(i, r[i]), cv::Scalar(230, 190, 150), 1);
  for (std::size_t i = 1; i < r.size(); ++i)
    cv::line(img, px(i - 1, roll[i - 1]), px(i, roll[i]), cv::Scalar(180, 60, 0), 2, cv::LINE_AA);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, title, {l, 25}, font, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "episode", {w / 2, h - 12}, font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", hi);
  cv::putText(img, buf, {5, t + 5}, font, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "%.0f", lo);
  cv::putText(img, buf, {5, h - b}, font, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "%zu", r.size());
  cv::putText(img, buf, {w - rt - 40, h - b + 20}, font, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "light: episode reward; dark: mean of last %d", window);
  cv::putText(img, buf, {w - 420, 25}, font, 0.45, cv::Scalar(180, 60, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) return "cannot write " + path;
  return {};
}

std::string write_path_map(const sim::World& w, const std::vector<Eigen::Vector2d>& path_m,
                           const std::string& title, const std::string& path) {
  sim::MapImageOptions o;
  o.driven_path_m = path_m;
  o.title = title;
  return sim::write_map_png(w, path, o);
}

}  // namespace parallax::dqn
