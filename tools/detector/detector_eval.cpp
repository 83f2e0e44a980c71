#include "tools/detector/detector_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace parallax::detector {

namespace fs = std::filesystem;
using std::size_t;

std::vector<Sample> load_split(const std::string& dir, const std::string& split, int iw, int ih,
                               std::string& error, int limit) {
  std::vector<Sample> out;
  const fs::path img_dir = fs::path(dir) / "images" / split;
  const fs::path lab_dir = fs::path(dir) / "labels" / split;
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(img_dir, ec))
    if (e.path().extension() == ".png") files.push_back(e.path());
  if (ec) {
    error = "cannot list " + img_dir.string() + ": " + ec.message();
    return {};
  }
  std::sort(files.begin(), files.end());
  if (limit >= 0 && files.size() > static_cast<size_t>(limit))
    files.resize(static_cast<size_t>(limit));
  for (const auto& f : files) {
    cv::Mat m = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    if (m.empty() || m.cols != iw || m.rows > ih) {
      error = "bad image " + f.string();
      return {};
    }
    Sample s;
    s.pixels.assign(static_cast<size_t>(iw) * static_cast<size_t>(ih), 0);
    for (int y = 0; y < m.rows; ++y)
      std::copy(m.ptr<std::uint8_t>(y), m.ptr<std::uint8_t>(y) + iw,
                s.pixels.begin() + static_cast<std::ptrdiff_t>(y) * iw);
    std::ifstream lf(lab_dir / (f.stem().string() + ".txt"));
    std::string line;
    while (std::getline(lf, line)) {
      std::istringstream ls(line);
      int c = 0;
      float cx = 0, cy = 0, w = 0, h = 0;
      if (!(ls >> c >> cx >> cy >> w >> h)) continue;
      GtBox b;
      b.cls = c;
      b.x0 = (cx - w / 2) * static_cast<float>(m.cols);
      b.x1 = (cx + w / 2) * static_cast<float>(m.cols);
      b.y0 = (cy - h / 2) * static_cast<float>(m.rows);
      b.y1 = (cy + h / 2) * static_cast<float>(m.rows);
      s.boxes.push_back(b);
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) error = "no images in " + img_dir.string();
  return out;
}

void augment(Sample& s, int iw, int rows, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto w = static_cast<size_t>(iw);
  if (u(rng) < 0.5) {
    for (int y = 0; y < rows; ++y)
      std::reverse(s.pixels.begin() + y * iw, s.pixels.begin() + (y + 1) * iw);
    for (GtBox& b : s.boxes) {
      const float x0 = static_cast<float>(iw) - b.x1;
      b.x1 = static_cast<float>(iw) - b.x0;
      b.x0 = x0;
    }
  }
  const double gain = 0.7 + 0.6 * u(rng);
  const double offset = (u(rng) - 0.5) * 50.0;
  const double gamma = 0.8 + 0.4 * u(rng);
  const double sigma = 4.0 * u(rng);
  std::array<double, 256> lut{};
  for (int p = 0; p < 256; ++p)
    lut[static_cast<size_t>(p)] = 255.0 * std::pow(p / 255.0, gamma) * gain + offset;
  std::normal_distribution<double> noise(0.0, 1.0);
  for (size_t i = 0; i < w * static_cast<size_t>(rows); ++i) {
    const double v = lut[s.pixels[i]] + sigma * noise(rng);
    s.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
}

namespace {
constexpr std::size_t kMaxCandidatesFloat = 512;  // DetectionDecoder's kMaxCandidates
float iou(const std::array<float, 4>& a, const std::array<float, 4>& b) {
  const float iw = std::max(0.0F, std::min(a[2], b[2]) - std::max(a[0], b[0]));
  const float ih = std::max(0.0F, std::min(a[3], b[3]) - std::max(a[1], b[1]));
  const float inter = iw * ih;
  const float uni = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
  return uni > 0 ? inter / uni : 0.0F;
}
}  // namespace

void decode_float(const std::vector<FloatLevel>& levels, int reg_max, int classes, int iw, int ih,
                  const perception::DecodeOptions& opt, perception::Detections& out) {
  struct Cand {
    float score;
    std::uint32_t anchor;
    std::uint8_t cls;
    std::array<float, 4> box;
  };
  std::vector<Cand> cands;
  std::uint32_t base = 0;
  for (const FloatLevel& l : levels) {
    const auto S = static_cast<float>(l.stride);
    for (int y = 0; y < l.height; ++y) {
      for (int x = 0; x < l.width; ++x) {
        const size_t cell =
            static_cast<size_t>(y) * static_cast<size_t>(l.width) + static_cast<size_t>(x);
        const float* c = l.cls + cell * static_cast<size_t>(classes);
        int best = 0;
        for (int k = 1; k < classes; ++k)
          if (c[k] > c[best]) best = k;
        const float score = 1.0F / (1.0F + std::exp(-c[best]));
        if (!(score > opt.score_threshold)) continue;
        const float* b = l.box + cell * static_cast<size_t>(4 * reg_max);
        std::array<float, 4> d{};
        for (int side = 0; side < 4; ++side) {
          const float* q = b + side * reg_max;
          const float mx = *std::max_element(q, q + reg_max);
          float se = 0, sie = 0;
          for (int i = 0; i < reg_max; ++i) {
            const float e = std::exp(q[i] - mx);
            se += e;
            sie += static_cast<float>(i) * e;
          }
          d[static_cast<size_t>(side)] = sie / se;
        }
        const float cx = (static_cast<float>(x) + 0.5F) * S,
                    cy = (static_cast<float>(y) + 0.5F) * S;
        std::array<float, 4> box{std::clamp(cx - d[0] * S, 0.0F, static_cast<float>(iw)),
                                 std::clamp(cy - d[1] * S, 0.0F, static_cast<float>(ih)),
                                 std::clamp(cx + d[2] * S, 0.0F, static_cast<float>(iw)),
                                 std::clamp(cy + d[3] * S, 0.0F, static_cast<float>(ih))};
        cands.push_back(
            {score, base + static_cast<std::uint32_t>(cell), static_cast<std::uint8_t>(best), box});
      }
    }
    base += static_cast<std::uint32_t>(l.height * l.width);
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
    return a.score != b.score ? a.score > b.score : a.anchor < b.anchor;
  });
  out = {};
  out.candidates = cands.size();
  if (cands.size() > kMaxCandidatesFloat) {
    out.candidates_dropped = cands.size() - kMaxCandidatesFloat;
    cands.resize(kMaxCandidatesFloat);
  }
  std::vector<bool> dead(cands.size(), false);
  for (size_t i = 0; i < cands.size() && out.count < opt.max_detections; ++i) {
    if (dead[i]) continue;
    const Cand& c = cands[i];
    out.items[out.count++] = {c.box[0], c.box[1], c.box[2], c.box[3], c.score, c.cls};
    for (size_t j = i + 1; j < cands.size(); ++j)
      if (!dead[j] && cands[j].cls == c.cls && iou(c.box, cands[j].box) > opt.iou_threshold)
        dead[j] = true;
  }
}

void MapAccumulator::add_image(const perception::Detections& d, const std::vector<GtBox>& gt,
                               float thr) {
  for (const GtBox& g : gt)
    if (g.cls >= 0 && g.cls < classes_) ++gt_count_[static_cast<size_t>(g.cls)];
  std::vector<bool> used(gt.size(), false);
  // detections are sorted by decreasing score
  for (size_t i = 0; i < d.count; ++i) {
    const auto& det = d.items[i];
    if (det.class_id >= classes_) continue;
    const std::array<float, 4> db{det.x0, det.y0, det.x1, det.y1};
    float best = thr;
    int bi = -1;
    for (size_t g = 0; g < gt.size(); ++g) {
      if (gt[g].cls != det.class_id || used[g]) continue;
      const float v = iou(db, {gt[g].x0, gt[g].y0, gt[g].x1, gt[g].y1});
      if (v >= best) {
        best = v;
        bi = static_cast<int>(g);
      }
    }
    if (bi >= 0) used[static_cast<size_t>(bi)] = true;
    dets_[det.class_id].push_back({det.score, bi >= 0});
  }
}

std::vector<double> MapAccumulator::per_class_ap() const {
  std::vector<double> ap(static_cast<size_t>(classes_), 0.0);
  for (size_t c = 0; c < ap.size(); ++c) {
    if (gt_count_[c] == 0) {
      ap[c] = -1;
      continue;
    }
    auto d = dets_[c];
    std::stable_sort(d.begin(), d.end(),
                     [](const Det& a, const Det& b) { return a.score > b.score; });
    std::vector<double> rec, prec;
    double tp = 0, fp = 0;
    for (const Det& x : d) {
      (x.tp ? tp : fp) += 1;
      rec.push_back(tp / gt_count_[c]);
      prec.push_back(tp / (tp + fp));
    }
    // all-point interpolation: envelope, then sum of precision over recall steps
    std::vector<double> mrec{0.0}, mpre{1.0};
    mrec.insert(mrec.end(), rec.begin(), rec.end());
    mpre.insert(mpre.end(), prec.begin(), prec.end());
    mrec.push_back(1.0);
    mpre.push_back(0.0);
    for (size_t i = mpre.size() - 1; i > 0; --i)
      mpre[i - 1] = std::max(mpre[i - 1], mpre[i]);
    double a = 0;
    for (size_t i = 1; i < mrec.size(); ++i)
      a += (mrec[i] - mrec[i - 1]) * mpre[i];
    ap[c] = a;
  }
  return ap;
}

MapAccumulator::PrecisionRecall MapAccumulator::at_threshold(int c, float score_threshold) const {
  PrecisionRecall r;
  if (c < 0 || c >= classes_) return r;
  r.gt = gt_count_[static_cast<size_t>(c)];
  for (const Det& x : dets_[static_cast<size_t>(c)]) {
    if (!(x.score > score_threshold)) continue;
    (x.tp ? r.tp : r.fp) += 1;
  }
  return r;
}

double MapAccumulator::map() const {
  double s = 0;
  int n = 0;
  for (double a : per_class_ap())
    if (a >= 0) {
      s += a;
      ++n;
    }
  return n ? s / n : 0.0;
}

bool plot_png(const std::string& path, const std::string& title,
              const std::vector<Series>& series) {
  const int W = 800, H = 500, L = 70, R = 20, T = 40, B = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  size_t n = 0;
  double lo = 1e300, hi = -1e300;
  for (const Series& s : series) {
    n = std::max(n, s.y.size());
    for (double v : s.y)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  }
  if (n == 0) return false;
  lo = std::min(lo, 0.0);
  if (hi <= lo) hi = lo + 1;
  auto px = [&](size_t i) {
    return L + static_cast<int>((W - L - R) * (n > 1 ? double(i) / double(n - 1) : 0.5));
  };
  auto py = [&](double v) {
    return T + static_cast<int>((H - T - B) * (1.0 - (v - lo) / (hi - lo)));
  };
  cv::rectangle(img, {L, T}, {W - R, H - B}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 5; ++k) {
    const double v = lo + (hi - lo) * k / 5.0;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    cv::line(img, {L, py(v)}, {W - R, py(v)}, cv::Scalar(220, 220, 220), 1);
    cv::putText(img, buf, {5, py(v) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
  }
  for (size_t i = 0; i < n; i += std::max<size_t>(1, n / 10)) {
    cv::putText(img, std::to_string(i + 1), {px(i) - 5, H - B + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1);
  }
  cv::putText(img, "epoch", {W / 2 - 20, H - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1);
  cv::putText(img, title, {L, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1);
  int ly = T + 20;
  for (const Series& s : series) {
    const cv::Scalar col(s.bgr[0], s.bgr[1], s.bgr[2]);
    for (size_t i = 1; i < s.y.size(); ++i)
      cv::line(img, {px(i - 1), py(s.y[i - 1])}, {px(i), py(s.y[i])}, col, 2);
    for (size_t i = 0; i < s.y.size(); ++i)
      cv::circle(img, {px(i), py(s.y[i])}, 3, col, -1);
    cv::line(img, {W - R - 170, ly - 4}, {W - R - 145, ly - 4}, col, 2);
    cv::putText(img, s.name, {W - R - 140, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0),
                1);
    ly += 18;
  }
  return cv::imwrite(path, img);
}

}  // namespace parallax::detector
