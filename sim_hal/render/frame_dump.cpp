#include "sim_hal/render/frame_dump.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

namespace parallax::sim {
namespace {

cv::Mat grey_view(const RenderTarget& f, const std::vector<std::uint8_t>& img) {
  // OpenCV wants non-const data; the Mat is only read.
  return cv::Mat(f.height_px, f.width_px, CV_8UC1, const_cast<std::uint8_t*>(img.data()));
}

cv::Mat colour_depth(const RenderTarget& f, double max_depth_m) {
  cv::Mat scaled(f.height_px, f.width_px, CV_8UC1);
  cv::Mat valid(f.height_px, f.width_px, CV_8UC1);
  for (int y = 0; y < f.height_px; ++y) {
    for (int x = 0; x < f.width_px; ++x) {
      const float z = f.depth_m[f.index(x, y)];
      const bool ok = std::isfinite(z) && z > 0.0f;
      valid.at<std::uint8_t>(y, x) = ok ? 255 : 0;
      const double t = ok ? std::clamp(z / max_depth_m, 0.0, 1.0) : 1.0;
      scaled.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - t)));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), valid == 0);  // no hit: black
  return colour;
}

// Hues a golden angle apart, so neighbouring ids get clearly different colours.
cv::Vec3b instance_colour(std::uint16_t id) {
  if (id == 0) return {40, 40, 40};
  const double hue = std::fmod(id * 0.6180339887498949, 1.0) * 6.0;
  const int sector = static_cast<int>(hue);
  const auto rise = static_cast<std::uint8_t>(std::lround(215.0 * (hue - sector)) + 40);
  const auto fall = static_cast<std::uint8_t>(255 - rise + 40);
  constexpr std::uint8_t kHi = 255;
  constexpr std::uint8_t kLo = 40;
  switch (sector) {  // BGR
    case 0:
      return {kLo, rise, kHi};
    case 1:
      return {kLo, kHi, fall};
    case 2:
      return {rise, kHi, kLo};
    case 3:
      return {kHi, fall, kLo};
    case 4:
      return {kHi, kLo, rise};
    default:
      return {fall, kLo, kHi};
  }
}

cv::Mat colour_instances(const RenderTarget& f) {
  cv::Mat out(f.height_px, f.width_px, CV_8UC3);
  for (int y = 0; y < f.height_px; ++y) {
    for (int x = 0; x < f.width_px; ++x) {
      out.at<cv::Vec3b>(y, x) = instance_colour(f.instance[f.index(x, y)]);
    }
  }
  return out;
}

cv::Scalar class_colour(ObstacleKind k) {
  switch (k) {
    case ObstacleKind::kPerson:
      return {40, 40, 255};  // BGR
    case ObstacleKind::kBox:
      return {40, 220, 40};
    case ObstacleKind::kPillar:
      return {255, 160, 40};
  }
  return {255, 255, 255};
}

cv::Mat annotated_left(const RenderTarget& f) {
  constexpr int kScale = 2;
  cv::Mat grey;
  cv::resize(grey_view(f, f.left), grey, cv::Size(), kScale, kScale, cv::INTER_NEAREST);
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  for (const ObstacleTruth& o : f.obstacles) {
    const cv::Scalar c = class_colour(o.kind);
    const cv::Point tl(o.box.x_min * kScale, o.box.y_min * kScale);
    const cv::Point br(o.box.x_max * kScale + kScale - 1, o.box.y_max * kScale + kScale - 1);
    cv::rectangle(out, tl, br, c, 1);
    char label[64];
    std::snprintf(label, sizeof label, "%s #%d %.0f%%", to_string(o.kind), o.id,
                  100.0 * o.visible_fraction);
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline);
    const int y = std::max(tl.y - 3, ts.height + 2);
    cv::rectangle(out, cv::Point(tl.x, y - ts.height - 2), cv::Point(tl.x + ts.width + 2, y + 2), c,
                  cv::FILLED);
    cv::putText(out, label, cv::Point(tl.x + 1, y), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace

bool dump_frame(const RenderTarget& frame, const std::filesystem::path& dir,
                const std::string& stem, const DumpOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return false;
  auto path = [&](const char* what) { return (dir / (stem + "_" + what + ".png")).string(); };
  bool ok = cv::imwrite(path("left"), grey_view(frame, frame.left));
  ok = cv::imwrite(path("right"), grey_view(frame, frame.right)) && ok;
  ok = cv::imwrite(path("depth"), colour_depth(frame, options.max_depth_m)) && ok;
  ok = cv::imwrite(path("instance"), colour_instances(frame)) && ok;
  ok = cv::imwrite(path("boxes"), annotated_left(frame)) && ok;
  return ok;
}

}  // namespace parallax::sim
