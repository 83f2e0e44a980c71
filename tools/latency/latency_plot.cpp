#include "tools/latency/latency_plot.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace parallax::latency {

namespace {

using nlohmann::ordered_json;

struct Row {
  std::string label;
  double p50 = NAN, p99 = NAN, max = NAN, budget = NAN;
  bool checked = true;
};

double num(const ordered_json& j, const char* k) {
  return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
}

}  // namespace

std::string write_latency_plot(const ordered_json& report, const std::string& path) {
  std::vector<Row> rows;
  for (const auto& s : report.value("stages", ordered_json::array())) {
    rows.push_back({s.value("stage", "?"), num(s, "p50_us"), num(s, "p99_us"), num(s, "max_us"),
                    num(s, "budget_us"), s.value("checked", true)});
  }
  for (const auto& t : report.value("tasks", ordered_json::array())) {
    const ordered_json e = t.value("exec", ordered_json::object());
    rows.push_back({"task " + t.value("task", std::string("?")), num(e, "p50_us"), num(e, "p99_us"),
                    num(e, "max_us"), num(t, "budget_us"), true});
  }
  const ordered_json e2e = report.value("end_to_end", ordered_json::object());
  rows.push_back({"end-to-end", num(e2e, "p50_us"), num(e2e, "p99_us"), num(e2e, "max_us"),
                  num(e2e, "limit_p99_us"), true});

  constexpr int kLeft = 170, kWidth = 900, kRowH = 34, kTop = 50;
  const int height = kTop + kRowH * static_cast<int>(rows.size()) + 60;
  cv::Mat img(height, kLeft + kWidth + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  const double lo = 0.0, hi = 6.0;  // log10 µs: 1 µs .. 1 s
  const auto x_of = [&](double us) {
    const double l = std::log10(std::max(us, 1.0));
    return kLeft + static_cast<int>((std::min(l, hi) - lo) / (hi - lo) * kWidth);
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, "parallax-fw timing, realtime runs: p50 o  p99 |  max x  (budget: bar)",
              {10, 25}, font, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (int d = 0; d <= 6; ++d) {
    const int x = x_of(std::pow(10.0, d));
    cv::line(img, {x, kTop - 5}, {x, height - 50}, cv::Scalar(220, 220, 220), 1);
    static const char* kTicks[] = {"1us", "10us", "100us", "1ms", "10ms", "100ms", "1s"};
    cv::putText(img, kTicks[d], {x - 15, height - 30}, font, 0.45, cv::Scalar(80, 80, 80), 1,
                cv::LINE_AA);
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    const int y = kTop + kRowH * static_cast<int>(i) + kRowH / 2;
    cv::putText(img, r.label, {10, y + 5}, font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    if (std::isfinite(r.budget)) {
      const bool over = std::isfinite(r.p99) && r.p99 > r.budget;
      const cv::Scalar c = !r.checked ? cv::Scalar(210, 210, 210)
                           : over     ? cv::Scalar(170, 170, 250)
                                      : cv::Scalar(180, 235, 180);
      cv::rectangle(img, {kLeft, y - 9}, {x_of(r.budget), y + 9}, c, cv::FILLED);
    }
    if (std::isfinite(r.p50)) cv::circle(img, {x_of(r.p50), y}, 5, cv::Scalar(160, 60, 0), 2);
    if (std::isfinite(r.p99))
      cv::line(img, {x_of(r.p99), y - 12}, {x_of(r.p99), y + 12}, cv::Scalar(0, 0, 200), 3);
    if (std::isfinite(r.max)) {
      const int x = x_of(r.max);
      cv::line(img, {x - 5, y - 5}, {x + 5, y + 5}, cv::Scalar(60, 60, 60), 2);
      cv::line(img, {x - 5, y + 5}, {x + 5, y - 5}, cv::Scalar(60, 60, 60), 2);
    }
  }
  try {
    if (!cv::imwrite(path, img)) return "cannot write " + path;
  } catch (const cv::Exception& e) {
    return "cannot write " + path + ": " + e.what();
  }
  return "";
}

}  // namespace parallax::latency
