#include "tools/hil/hil_plots.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/world/map_image.hpp"
#include "tools/hil/json_lookup.hpp"

namespace parallax::hil {

namespace {

using nlohmann::json;
const auto kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar class_colour(const std::string& name) {
  if (name == "person") return {40, 40, 230};  // BGR
  if (name == "box") return {20, 160, 240};
  if (name == "pillar") return {200, 80, 40};
  return {160, 0, 160};
}

void label(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& c) {
  cv::putText(img, s, at, kFont, scale, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
  cv::putText(img, s, at, kFont, scale, c, 1, cv::LINE_AA);
}

std::string write_png(const cv::Mat& img, const std::string& path) {
  try {
    if (!cv::imwrite(path, img)) return "cannot write " + path;
  } catch (const cv::Exception& e) {
    return "cannot write " + path + ": " + e.what();
  }
  return "";
}

// render_map's placement (sim_hal/world/map_image.cpp): arena origin at pixel (50, 70 +
// size_y * ppm), north up, default 100 px/m. Kept in step with it by hand.
constexpr double kMapPxPerM = 100.0;
cv::Point map_px(const sim::World& w, const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(50 + p.x() * kMapPxPerM)),
          static_cast<int>(std::lround(70 + (w.size_y_m - p.y()) * kMapPxPerM))};
}

}  // namespace

std::optional<Eigen::Vector2d> project_detection(const TelemetryRecord& r,
                                                 const TelemetryDetection& d) {
  if (!r.has_pose || !(d.distance_m > 0.0)) return std::nullopt;
  const auto& cam = config::kDefaultRobot.camera;
  const double u = 0.5 * (d.x0 + d.x1);
  // Pinhole: image x grows to the right, i.e. towards -y of the camera's body frame.
  const double lateral_m = -d.distance_m * (u - cam.cx_px()) / cam.fx_px();
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  const double fwd = cam.mount_forward_m + d.distance_m;
  return Eigen::Vector2d(r.x_m + c * fwd - s * lateral_m, r.y_m + s * fwd + c * lateral_m);
}

sim::MapGridLayer grid_layer(const FirmwareGrid& grid) {
  sim::MapGridLayer g;
  g.min_x_m = grid.origin_x_m;
  g.min_y_m = grid.origin_y_m;
  g.cell_m = grid.resolution_m;
  g.cols = grid.width;
  g.rows = grid.height;
  g.cells.resize(static_cast<std::size_t>(g.cols) * static_cast<std::size_t>(g.rows));
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      g.cells[static_cast<std::size_t>(r) * g.cols + c] =
          static_cast<sim::MapGridLayer::Cell>(grid.cell(c, r));
    }
  }
  char label[64];
  std::snprintf(label, sizeof(label), "firmware grid at %.1f s", grid.mission_t_s);
  g.label = label;
  return g;
}

sim::MapTracksLayer tracks_layer(const std::vector<TelemetryRecord>& telemetry) {
  sim::MapTracksLayer layer;
  layer.label = "firmware track";
  for (const auto& r : telemetry) {
    if (r.kind != "decision") continue;
    for (const auto& p : r.people) {
      layer.samples.push_back(
          {p.id, r.t_s, {p.x_m, p.y_m}, {p.vx_m_s, p.vy_m_s}, p.sigma_m, p.confirmed});
    }
  }
  return layer;
}

namespace {

const cv::Scalar kSubgoal(150, 140, 0);  // teal

// Where a subgoal was active: the pose marked, the subgoal (a ring, each distinct one
// once) and, every 10th such decision, a thin line from the pose to it. Returns how many
// decisions had one.
int draw_subgoals(cv::Mat& img, const sim::World& world,
                  const std::vector<TelemetryRecord>& telemetry) {
  int active = 0;
  std::vector<cv::Point> rings;
  for (const auto& r : telemetry) {
    if (r.kind != "decision" || !r.has_pose || !r.has_target || !r.subgoal_active) continue;
    const cv::Point at = map_px(world, {r.x_m, r.y_m});
    const cv::Point target = map_px(world, {r.target_x_m, r.target_y_m});
    if (active % 10 == 0) cv::line(img, at, target, kSubgoal, 1, cv::LINE_AA);
    cv::circle(img, at, 3, kSubgoal, cv::FILLED, cv::LINE_AA);
    if (std::none_of(rings.begin(), rings.end(), [&](const cv::Point& p) {
          return std::abs(p.x - target.x) + std::abs(p.y - target.y) < 4;
        })) {
      rings.push_back(target);
      cv::circle(img, target, 5, kSubgoal, 2, cv::LINE_AA);
    }
    ++active;
  }
  return active;
}

}  // namespace

void draw_subgoal_heading(cv::Mat& tile, const TelemetryRecord& r, double scale) {
  if (!r.has_pose || !r.has_target || !r.subgoal_active) return;
  const auto& cam = config::kDefaultRobot.camera;
  const double c = std::cos(r.yaw_rad), s = std::sin(r.yaw_rad);
  // From the eye, in the camera's body frame (x forward, y left).
  const double dx = r.target_x_m - (r.x_m + c * cam.mount_forward_m);
  const double dy = r.target_y_m - (r.y_m + s * cam.mount_forward_m);
  const double fwd = c * dx + s * dy, left = -s * dx + c * dy;
  const double bearing = std::atan2(left, fwd);  // CCW positive: left of the heading
  const double dist = std::hypot(dx, dy);
  const double deg = bearing * 180.0 / std::numbers::pi;
  char text[64];
  std::snprintf(text, sizeof(text), "subgoal %.0f deg %s, %.1f m", std::abs(deg),
                deg >= 0 ? "left" : "right", dist);
  const int h = tile.rows, w = tile.cols;
  int baseline = 0;
  const int text_w = cv::getTextSize(text, kFont, 0.45, 3, &baseline).width;
  const int text_x_max = std::max(4, w - text_w - 4);
  const double u = fwd > 0.0 ? cam.cx_px() - cam.fx_px() * left / fwd : -1.0;
  if (fwd > 0.0 && u >= 0.0 && u < cam.width_px) {
    const int x = static_cast<int>(std::lround(u * scale));
    for (int y = 30; y < h - 4; y += 12)
      cv::line(tile, {x, y}, {x, std::min(h - 4, y + 7)}, kSubgoal, 2, cv::LINE_AA);
    cv::drawMarker(tile, {x, h - 16}, kSubgoal, cv::MARKER_TRIANGLE_UP, 14, 2, cv::LINE_AA);
    label(tile, text, {std::clamp(x - text_w / 2, 4, text_x_max), h - 28}, 0.45, kSubgoal);
  } else {
    const bool to_left = bearing >= 0.0;
    const int y = h / 2;
    const int x_tip = to_left ? 6 : w - 6;
    const int x_tail = to_left ? 46 : w - 46;
    cv::arrowedLine(tile, {x_tail, y}, {x_tip, y}, kSubgoal, 3, cv::LINE_AA, 0, 0.4);
    label(tile, text, {to_left ? 6 : text_x_max, y + 22}, 0.45, kSubgoal);
  }
}

std::string write_mission_map(const sim::World& world,
                              const std::vector<Eigen::Vector2d>& driven_path_m,
                              const std::vector<TelemetryRecord>& telemetry,
                              const std::string& title, const std::string& path,
                              const FirmwareGrid* grid) {
  sim::MapImageOptions mo;
  mo.px_per_m = kMapPxPerM;
  mo.driven_path_m = driven_path_m;
  mo.title = title;
  if (grid != nullptr) mo.grid = grid_layer(*grid);
  mo.tracks = tracks_layer(telemetry);
  cv::Mat img = sim::render_map(world, mo);
  const int subgoal_decisions = draw_subgoals(img, world, telemetry);
  if (subgoal_decisions > 0) {  // the driven path again, over the subgoal marks
    for (std::size_t i = 1; i < driven_path_m.size(); ++i) {
      cv::line(img, map_px(world, driven_path_m[i - 1]), map_px(world, driven_path_m[i]),
               cv::Scalar(30, 30, 30), 2, cv::LINE_AA);
    }
  }
  int shown = 0;
  for (const auto& r : telemetry) {
    for (const auto& d : r.detections) {
      const auto p = project_detection(r, d);
      if (!p) continue;
      cv::circle(img, map_px(world, *p), 4, class_colour(d.class_name), cv::FILLED, cv::LINE_AA);
      ++shown;
    }
  }
  // Below render_map's legend panel and scale bar, right of the arena.
  const int x0 = 50 + static_cast<int>(std::ceil(world.size_x_m * kMapPxPerM)) + 40;
  // 440 below render_map's usual nine legend rows; 26 px more for each further row.
  const int y = 440 + 26 * (sim::map_legend_rows(world, mo) - 9);
  label(img, "firmware detections, projected: " + std::to_string(shown), {x0, y}, 0.5,
        cv::Scalar(0, 0, 0));
  int x = x0;
  for (const char* c : {"person", "box", "pillar"}) {
    cv::circle(img, {x + 5, y + 20}, 5, class_colour(c), cv::FILLED, cv::LINE_AA);
    label(img, c, {x + 14, y + 25}, 0.45, cv::Scalar(0, 0, 0));
    x += 90;
  }
  if (subgoal_decisions > 0 || grid != nullptr) {
    const int ys = y + 50;
    // A short world's map is shorter than this panel: extend it downwards, white.
    if (img.rows < ys + 40) {
      cv::copyMakeBorder(img, img, 0, ys + 40 - img.rows, 0, 0, cv::BORDER_CONSTANT,
                         cv::Scalar(255, 255, 255));
    }
    char buf[96];
    std::snprintf(buf, sizeof(buf), "subgoal in %d decisions (%.1f s)", subgoal_decisions,
                  subgoal_decisions / config::kDefaultRobot.camera.rate_hz);
    label(img, buf, {x0, ys}, 0.5, cv::Scalar(0, 0, 0));
    cv::circle(img, {x0 + 5, ys + 20}, 3, kSubgoal, cv::FILLED, cv::LINE_AA);
    label(img, "pose then", {x0 + 14, ys + 25}, 0.45, cv::Scalar(0, 0, 0));
    cv::circle(img, {x0 + 125, ys + 20}, 5, kSubgoal, 2, cv::LINE_AA);
    label(img, "subgoal", {x0 + 136, ys + 25}, 0.45, cv::Scalar(0, 0, 0));
  }
  return write_png(img, path);
}

std::string write_frame_strip(const std::string& frames_dir,
                              const std::vector<TelemetryRecord>& telemetry, double camera_period_s,
                              const std::string& path, int max_frames) {
  std::vector<std::pair<std::uint64_t, std::string>> frames;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(frames_dir, ec)) {
    const std::string name = e.path().filename().string();
    unsigned long long counter = 0;
    if (std::sscanf(name.c_str(), "left_%llu.png", &counter) == 1)
      frames.emplace_back(counter, e.path().string());
  }
  if (frames.empty()) return "no frames in " + frames_dir;
  std::sort(frames.begin(), frames.end());
  std::vector<std::pair<std::uint64_t, std::string>> chosen;
  const std::size_t n = std::min<std::size_t>(frames.size(), std::max(1, max_frames));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = n == 1 ? 0 : i * (frames.size() - 1) / (n - 1);
    if (chosen.empty() || chosen.back().first != frames[k].first) chosen.push_back(frames[k]);
  }
  std::vector<cv::Mat> tiles;
  for (const auto& [counter, file] : chosen) {
    const cv::Mat grey = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) continue;
    cv::Mat tile;
    cv::cvtColor(grey, tile, cv::COLOR_GRAY2BGR);
    cv::resize(tile, tile, {}, 2.0, 2.0, cv::INTER_NEAREST);  // readable labels
    const double capture_s = static_cast<double>(counter - 1) * camera_period_s;
    const TelemetryRecord* r = record_for_frame(telemetry, counter, capture_s, camera_period_s);
    char head[96];
    std::snprintf(head, sizeof(head), "frame %llu  t %.1f s%s%s",
                  static_cast<unsigned long long>(counter), capture_s, r ? "  " : "  (no decision)",
                  r ? r->supervisor.c_str() : "");
    label(tile, head, {6, 18}, 0.5, cv::Scalar(0, 120, 0));
    if (r != nullptr) {
      for (const auto& d : r->detections) {
        const cv::Scalar c = class_colour(d.class_name);
        cv::rectangle(tile, cv::Point2d(d.x0 * 2, d.y0 * 2), cv::Point2d(d.x1 * 2, d.y1 * 2), c, 2);
        char text[64];
        if (d.distance_m > 0) {
          std::snprintf(text, sizeof(text), "%s %.2f %.2fm", d.class_name.c_str(), d.score,
                        d.distance_m);
        } else {
          std::snprintf(text, sizeof(text), "%s %.2f", d.class_name.c_str(), d.score);
        }
        label(tile, text,
              {static_cast<int>(d.x0 * 2) + 2, std::max(34, static_cast<int>(d.y0 * 2) - 4)}, 0.45,
              c);
      }
    }
    if (r != nullptr) draw_subgoal_heading(tile, *r, 2.0);
    tiles.push_back(tile);
  }
  if (tiles.empty()) return "cannot read the frames in " + frames_dir;
  const int cols = std::min<int>(4, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  const int tw = tiles[0].cols, th = tiles[0].rows, gap = 4;
  cv::Mat strip(rows * (th + gap) + gap, cols * (tw + gap) + gap, CV_8UC3, cv::Scalar(40, 40, 40));
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const int c = static_cast<int>(i) % cols, rr = static_cast<int>(i) / cols;
    if (tiles[i].cols != tw || tiles[i].rows != th) continue;
    tiles[i].copyTo(strip(cv::Rect(gap + c * (tw + gap), gap + rr * (th + gap), tw, th)));
  }
  return write_png(strip, path);
}

std::vector<HistogramBin> histogram_bins(const json& stat) {
  std::vector<HistogramBin> out;
  if (!stat.is_object()) return out;
  const json* h = find_any(stat, {"histogram", "hist"});
  const json& src = h != nullptr ? *h : stat;
  if (src.is_object()) {
    const double scale = find_any(src, {"lower_ns", "lo_ns"}) ? 1e-3 : 1.0;
    const json* lo = find_any(src, {"lower_us", "lo_us", "lower_ns", "lo_ns"});
    const json* hi = find_any(src, {"upper_us", "hi_us", "upper_ns", "hi_ns"});
    const json* n = find_any(src, {"counts", "count"});
    if (lo && hi && n && lo->is_array() && hi->is_array() && n->is_array() &&
        lo->size() == n->size() && hi->size() == n->size()) {
      for (std::size_t i = 0; i < n->size(); ++i)
        out.push_back({(*lo)[i].get<double>() * scale, (*hi)[i].get<double>() * scale,
                       (*n)[i].get<double>()});
      return out;
    }
  }
  const json* bins = src.is_array() ? &src : find_any(src, {"bins"});
  if (bins == nullptr || !bins->is_array()) return out;
  for (const auto& b : *bins) {
    if (b.is_array() && b.size() == 3) {
      out.push_back({b[0].get<double>(), b[1].get<double>(), b[2].get<double>()});
    } else if (b.is_object()) {
      const auto lo = micros_of(b, "lo").value_or(micros_of(b, "lower").value_or(0.0));
      const auto hi = micros_of(b, "hi").value_or(micros_of(b, "upper").value_or(lo));
      out.push_back({lo, hi, number_or(b, {"count", "n"}, 0.0)});
    }
  }
  return out;
}

// p50 / p99 / max bars per named latency, on a log scale (stages differ by 1000x).
std::string write_latency_bars(const json& summaries, const std::string& path) {
  std::vector<std::pair<std::string, std::array<double, 3>>> rows;
  for (auto it = summaries.begin(); it != summaries.end(); ++it) {
    const json& v = it.value();
    if (!v.is_object()) continue;
    std::array<double, 3> q{};
    for (int i = 0; i < 3; ++i) {
      const char* k = i == 0 ? "p50" : i == 1 ? "p99" : "max";
      q[i] = v.contains(k) && v[k].is_number() ? v[k].get<double>() : 0.0;
    }
    rows.emplace_back(it.key(), q);
  }
  const int row_h = 34, l = 150, rgt = 230, t = 60;
  const int w = 1000, h = t + std::max<int>(1, static_cast<int>(rows.size())) * row_h + 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  label(img, "latency per stage: p50 / p99 / max (log scale, microseconds)", {l - 140, 28}, 0.6,
        cv::Scalar(0, 0, 0));
  if (rows.empty()) {
    label(img, "no latency data from the firmware", {l, t + 20}, 0.6, cv::Scalar(0, 0, 200));
    return write_png(img, path);
  }
  double top = 1.0;
  for (const auto& r : rows)
    top = std::max(top, r.second[2]);
  const double decades = std::ceil(std::log10(top * 1.01));
  auto px = [&](double us) {
    const double f = std::log10(std::max(us, 1.0)) / std::max(decades, 1.0);
    return l + static_cast<int>(f * (w - l - rgt));
  };
  const cv::Scalar colours[3] = {{180, 110, 40}, {60, 160, 240}, {60, 60, 200}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int y = t + static_cast<int>(i) * row_h;
    label(img, rows[i].first, {10, y + 20}, 0.5, cv::Scalar(0, 0, 0));
    for (int k = 2; k >= 0; --k) {  // max behind p99 behind p50
      const int inset = (2 - k) * 5;
      cv::rectangle(img, {l, y + 4 + inset}, {px(rows[i].second[k]), y + row_h - 4 - inset},
                    colours[k], cv::FILLED);
    }
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.0f / %.0f / %.0f", rows[i].second[0], rows[i].second[1],
                  rows[i].second[2]);
    label(img, buf, {w - rgt + 15, y + 22}, 0.45, cv::Scalar(0, 0, 0));
  }
  int lx = l;
  for (int k = 0; k < 3; ++k) {
    cv::rectangle(img, {lx, h - 18}, {lx + 14, h - 6}, colours[k], cv::FILLED);
    label(img,
          k == 0   ? "p50"
          : k == 1 ? "p99"
                   : "max",
          {lx + 18, h - 7}, 0.45, cv::Scalar(0, 0, 0));
    lx += 70;
  }
  label(img, "(see the report for which clock each latency is measured on)", {lx + 10, h - 7}, 0.4,
        cv::Scalar(90, 90, 90));
  for (int d = 0; d <= static_cast<int>(decades); ++d) {
    const double us = std::pow(10.0, d);
    cv::line(img, {px(us), t}, {px(us), h - 50}, cv::Scalar(200, 200, 200));
    char buf[24];
    std::snprintf(buf, sizeof(buf), "%g", us);
    label(img, buf, {px(us) - 10, h - 34}, 0.45, cv::Scalar(0, 0, 0));
  }
  return write_png(img, path);
}

std::string write_latency_histogram(const json& firmware_report,
                                    const std::vector<TelemetryRecord>& telemetry,
                                    const json& summaries, const std::string& path) {
  std::vector<HistogramBin> bins;
  std::string source;
  if (const json* e = find_any(firmware_report,
                               {"e2e_latency_us", "end_to_end_latency_us", "e2e_latency",
                                "end_to_end_latency", "end_to_end", "latency_us.e2e", "e2e"})) {
    bins = histogram_bins(*e);
    source = "firmware report histogram";
  }
  std::vector<double> samples;
  if (bins.empty()) {
    for (const auto& r : telemetry) {
      if (r.e2e_us) samples.push_back(*r.e2e_us);
    }
    if (!samples.empty()) {
      const double top = *std::max_element(samples.begin(), samples.end()) * 1.05 + 1.0;
      constexpr int kBins = 40;
      for (int i = 0; i < kBins; ++i)
        bins.push_back({top * i / kBins, top * (i + 1) / kBins, 0});
      for (const double s : samples) {
        bins[std::min(kBins - 1, static_cast<int>(s / top * kBins))].count += 1;
      }
      source = "telemetry, " + std::to_string(samples.size()) + " decisions";
    }
  }
  if (bins.empty() && summaries.is_object() && !summaries.empty())
    return write_latency_bars(summaries, path);
  // Drop empty bins at both ends so the plot shows where the samples are.
  while (!bins.empty() && bins.back().count <= 0)
    bins.pop_back();
  auto first = std::find_if(bins.begin(), bins.end(), [](const auto& b) { return b.count > 0; });
  bins.erase(bins.begin(), first);
  const int w = 900, h = 420, l = 70, rgt = 20, t = 50, b = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  label(img, "end-to-end latency: frame capture -> wheel command on the bus", {l, 28}, 0.6,
        cv::Scalar(0, 0, 0));
  if (bins.empty()) {
    label(img, "no latency data (the firmware reported no histogram and no e2e_us)", {l, h / 2},
          0.6, cv::Scalar(0, 0, 200));
    return write_png(img, path);
  }
  const double x_lo = bins.front().lo_us, x_hi = std::max(bins.back().hi_us, x_lo + 1.0);
  double peak = 0, total = 0;
  for (const auto& bin : bins) {
    peak = std::max(peak, bin.count / std::max(bin.hi_us - bin.lo_us, 1e-9));
    total += bin.count;
  }
  auto px = [&](double us) {
    return l + static_cast<int>((us - x_lo) / (x_hi - x_lo) * (w - l - rgt));
  };
  cv::rectangle(img, {l, t}, {w - rgt, h - b}, cv::Scalar(0, 0, 0));
  for (const auto& bin : bins) {
    // Bars show density (count per µs), so unequal bin widths do not mislead.
    const double dens = bin.count / std::max(bin.hi_us - bin.lo_us, 1e-9);
    const int top = h - b - static_cast<int>(dens / peak * (h - b - t - 5));
    cv::rectangle(img, {px(bin.lo_us), top}, {std::max(px(bin.hi_us) - 1, px(bin.lo_us)), h - b},
                  cv::Scalar(180, 110, 40), cv::FILLED);
  }
  char buf[160];
  for (int i = 0; i <= 4; ++i) {
    const double us = x_lo + (x_hi - x_lo) * i / 4;
    std::snprintf(buf, sizeof(buf), "%.0f", us);
    label(img, buf, {px(us) - (i == 4 ? 45 : 15), h - b + 20}, 0.45, cv::Scalar(0, 0, 0));
  }
  label(img, "microseconds", {w / 2 - 50, h - 15}, 0.5, cv::Scalar(0, 0, 0));
  std::snprintf(buf, sizeof(buf), "%s, %.0f samples", source.c_str(), total);
  label(img, buf, {l, t - 6}, 0.45, cv::Scalar(90, 90, 90));
  return write_png(img, path);
}

}  // namespace parallax::hil
