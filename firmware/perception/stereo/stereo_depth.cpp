#include "firmware/perception/stereo/stereo_depth.hpp"

#include <algorithm>
#include <cmath>

namespace parallax::perception {

namespace {

inline int clampi(int v, int lo, int hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// Median of v[0, n) (reorders it); n > 0.
float median_inplace(float* v, std::size_t n) {
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

}  // namespace

// ---------------------------------------------------------------------------------------

StereoStatus BoxDepthEstimator::init(const StereoCalibration& calibration,
                                     const BoxDepthConfig& config) {
  ready_ = false;
  if (calibration.check() != StereoStatus::kOk) return StereoStatus::kBadCalibration;
  if (config.max_roi_width_px < 3 || config.max_roi_height_px < 3 ||
      config.max_roi_width_px * config.max_roi_height_px > kMaxBoxRoiPx ||
      !(config.shrink_x >= 0.0F && config.shrink_x < 0.5F) ||
      !(config.shrink_top >= 0.0F && config.shrink_bottom >= 0.0F &&
        config.shrink_top + config.shrink_bottom < 1.0F)) {
    return StereoStatus::kBadInput;
  }
  StereoStatus s = matcher_.init(calibration.width_px, config.matcher);
  if (s == StereoStatus::kOk) s = helper_matcher_.init(calibration.width_px, config.matcher);
  if (s != StereoStatus::kOk) return s;
  cal_ = calibration;
  cfg_ = config;
  disp_.create(config.max_roi_height_px, config.max_roi_width_px, CV_32FC1);
  slot_disp_.create(static_cast<int>(kMaxDetections) * config.max_roi_height_px,
                    config.max_roi_width_px, CV_32FC1);
  samples_.assign(static_cast<std::size_t>(kMaxBoxRoiPx), 0.0F);
  histogram_.assign(2 * static_cast<std::size_t>(config.matcher.max_disparity_px) + 2, 0);
  ready_ = true;
  return StereoStatus::kOk;
}

BoxDepth BoxDepthEstimator::measure(const GreyView& left, const GreyView& right,
                                    const Detection& det) {
  return measure(left, right, det, std::span<const Occluder>{});
}

std::size_t BoxDepthEstimator::measure_frame(const GreyView& left, const GreyView& right,
                                             const Detections& dets,
                                             std::array<BoxDepth, kMaxDetections>& out) {
  begin_frame(left, right, dets);
  while (match_next(0)) {
  }
  return finish_frame(out);
}

std::size_t BoxDepthEstimator::begin_frame(const GreyView& left, const GreyView& right,
                                           const Detections& dets) {
  frame_boxes_ = occlusion_order(dets, order_);
  frame_dets_ = &dets;
  frame_left_ = left;
  frame_right_ = right;
  next_slot_.store(0, std::memory_order_relaxed);
  return frame_boxes_;
}

bool BoxDepthEstimator::match_next(int worker) {
  if (frame_dets_ == nullptr || worker < 0 || worker >= kMatchWorkers) return false;
  const int k = next_slot_.fetch_add(1, std::memory_order_relaxed);
  if (k < 0 || static_cast<std::size_t>(k) >= frame_boxes_) return false;
  Slot& slot = slots_[static_cast<std::size_t>(k)];
  slot.result = BoxDepth{};
  slot.disparity = DisparityView{};
  const int rows = cfg_.max_roi_height_px;
  auto* buffer = reinterpret_cast<float*>(slot_disp_.ptr(k * rows));
  slot.matched = match_box(worker == 0 ? matcher_ : helper_matcher_, frame_left_, frame_right_,
                           frame_dets_->items[order_[static_cast<std::size_t>(k)]], buffer,
                           slot_disp_.step / sizeof(float), slot.result, slot.disparity);
  return true;
}

std::size_t BoxDepthEstimator::finish_frame(std::array<BoxDepth, kMaxDetections>& out) {
  if (frame_dets_ == nullptr) return 0;
  const std::size_t n = frame_boxes_;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order_[k];
    const Detection& d = frame_dets_->items[i];
    Slot& slot = slots_[k];
    if (slot.matched) {
      evaluate(slot.result, slot.disparity, std::span<const Occluder>(occluders_.data(), k));
    }
    out[i] = slot.result;
    const BoxDepth& r = out[i];
    occluders_[k] = make_occluder(d, r.ok(), r.disparity_px, r.distance_m, cfg_.occluder_margin_px,
                                  cfg_.occluder_band_fraction, cfg_.occluder_band_px, cal_.width_px,
                                  cal_.height_px);
  }
  frame_dets_ = nullptr;
  return n;
}

// The matched region of box `det`: clipped to the image, shrunk to the box's interior and
// capped at the largest ROI, in r.roi; false (r.status set) when nothing of it is left.
bool BoxDepthEstimator::box_roi(const Detection& det, int width_px, int height_px,
                                BoxDepth& r) const {
  const float w = static_cast<float>(width_px);
  const float h = static_cast<float>(height_px);
  const float bx0 = std::min(det.x0, det.x1);
  const float bx1 = std::max(det.x0, det.x1);
  const float by0 = std::min(det.y0, det.y1);
  const float by1 = std::max(det.y0, det.y1);
  if (bx1 < 0.0F || by1 < 0.0F || bx0 > w - 1.0F || by0 > h - 1.0F) {
    r.status = StereoStatus::kOutsideImage;
    return false;
  }
  // Clip, then shrink to the interior.
  const float cx0 = std::max(bx0, 0.0F);
  const float cx1 = std::min(bx1, w - 1.0F);
  const float cy0 = std::max(by0, 0.0F);
  const float cy1 = std::min(by1, h - 1.0F);
  const float bw = cx1 - cx0 + 1.0F;
  const float bh = cy1 - cy0 + 1.0F;
  if (bw < static_cast<float>(cfg_.min_box_px) || bh < static_cast<float>(cfg_.min_box_px)) {
    r.status = StereoStatus::kEmptyBox;
    return false;
  }
  int x0 = static_cast<int>(std::lround(cx0 + cfg_.shrink_x * bw));
  int x1 = static_cast<int>(std::lround(cx1 - cfg_.shrink_x * bw));
  int y0 = static_cast<int>(std::lround(cy0 + cfg_.shrink_top * bh));
  int y1 = static_cast<int>(std::lround(cy1 - cfg_.shrink_bottom * bh));
  if (x1 < x0) x0 = x1 = (x0 + x1) / 2;
  if (y1 < y0) y0 = y1 = (y0 + y1) / 2;
  if (x1 - x0 + 1 > cfg_.max_roi_width_px) {
    const int c = (x0 + x1) / 2;
    x0 = c - cfg_.max_roi_width_px / 2;
    x1 = x0 + cfg_.max_roi_width_px - 1;
  }
  if (y1 - y0 + 1 > cfg_.max_roi_height_px) {
    const int c = (y0 + y1) / 2;
    y0 = c - cfg_.max_roi_height_px / 2;
    y1 = y0 + cfg_.max_roi_height_px - 1;
  }
  x0 = clampi(x0, 0, width_px - 1);
  x1 = clampi(x1, 0, width_px - 1);
  y0 = clampi(y0, 0, height_px - 1);
  y1 = clampi(y1, 0, height_px - 1);
  r.roi = PixelRect{x0, y0, x1, y1};
  return true;
}

// The disparity of the nearest strong cluster of `out`'s samples: r.disparity_px (their
// median), r.spread_px and r.inliers; false (r.status set) when there is none.
bool BoxDepthEstimator::nearest_cluster(const DisparityView& out, BoxDepth& r) {
  // Histogram (0.5 px bins), nearest strong peak, median of the samples around it.
  std::fill(histogram_.begin(), histogram_.end(), 0);
  const int bins = static_cast<int>(histogram_.size());
  std::size_t n = 0;
  for (int y = 0; y < out.height_px; ++y) {
    const float* row = out.row(y);
    for (int x = 0; x < out.width_px; ++x) {
      if (row[x] < 0.0F) continue;
      samples_[n++] = row[x];
      ++histogram_[static_cast<std::size_t>(clampi(static_cast<int>(row[x] * 2.0F), 0, bins - 1))];
    }
  }
  auto smooth = [&](int b) {
    int s = histogram_[static_cast<std::size_t>(b)];
    if (b > 0) s += histogram_[static_cast<std::size_t>(b) - 1];
    if (b + 1 < bins) s += histogram_[static_cast<std::size_t>(b) + 1];
    return s;
  };
  int peak = 0;
  for (int b = 0; b < bins; ++b)
    peak = std::max(peak, smooth(b));
  int chosen = -1;
  const float keep = cfg_.cluster_keep_fraction * static_cast<float>(peak);
  for (int b = bins - 1; b >= 0; --b) {
    const int s = smooth(b);
    if (static_cast<float>(s) < keep || s == 0) continue;
    const bool local_max = (b + 1 >= bins || s >= smooth(b + 1)) && (b == 0 || s >= smooth(b - 1));
    if (local_max) {
      chosen = b;
      break;
    }
  }
  if (chosen < 0) {
    r.status = StereoStatus::kNoValidDisparity;
    return false;
  }
  const float centre = (static_cast<float>(chosen) + 0.5F) * 0.5F;
  const float half = std::max(cfg_.inlier_halfwidth_px, 0.06F * centre);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::fabs(samples_[i] - centre) <= half) samples_[m++] = samples_[i];
  }
  if (m < static_cast<std::size_t>(std::max(3, cfg_.min_valid_px / 2))) {
    r.status = StereoStatus::kNoValidDisparity;
    return false;
  }
  const float d = median_inplace(samples_.data(), m);
  for (std::size_t i = 0; i < m; ++i)
    samples_[i] = std::fabs(samples_[i] - d);
  r.spread_px = median_inplace(samples_.data(), m);
  r.inliers = static_cast<int>(m);
  r.disparity_px = d;
  return true;
}

bool BoxDepthEstimator::match_box(CensusMatcher& matcher, const GreyView& left,
                                  const GreyView& right, const Detection& det, float* buffer,
                                  std::size_t stride, BoxDepth& r, DisparityView& out) const {
  if (!ready_) return false;
  r.status = StereoStatus::kBadInput;
  if (!left.valid() || !right.valid() || left.width_px != cal_.width_px ||
      left.height_px != cal_.height_px || right.width_px != left.width_px ||
      right.height_px != left.height_px) {
    return false;
  }
  if (!std::isfinite(det.x0) || !std::isfinite(det.x1) || !std::isfinite(det.y0) ||
      !std::isfinite(det.y1)) {
    return false;
  }
  if (!box_roi(det, left.width_px, left.height_px, r)) return false;
  out = DisparityView{buffer, r.roi.width_px(), r.roi.height_px(), stride};
  MatchStats st;
  const StereoStatus ms = matcher.match(left, right, r.roi, out, &st);
  if (ms != StereoStatus::kOk) {
    r.status = ms;
    out = DisparityView{};
    return false;
  }
  r.roi_px = st.pixels;
  r.textured_px = st.textured;
  r.valid_px = st.valid;
  return true;
}

void BoxDepthEstimator::evaluate(BoxDepth& r, const DisparityView& out,
                                 std::span<const Occluder> nearer) {
  if (static_cast<float>(r.textured_px) <
      cfg_.min_texture_fraction * static_cast<float>(r.roi_px)) {
    r.status = StereoStatus::kNoTexture;
    return;
  }
  if (r.valid_px < cfg_.min_valid_px ||
      static_cast<float>(r.valid_px) <
          cfg_.min_valid_fraction * static_cast<float>(r.textured_px)) {
    r.status = StereoStatus::kNoValidDisparity;
    return;
  }
  if (!nearer.empty()) {
    const MaskResult mk = mask_occluded(out, r.roi, nearer);
    const int kept = r.valid_px - mk.masked_px;
    r.occluded_px = mk.masked_px;
    r.occluder_m = mk.nearest_m;
    r.visible_fraction = static_cast<float>(kept) / static_cast<float>(r.valid_px);
    if (kept < cfg_.min_valid_px || r.visible_fraction < cfg_.min_visible_fraction) {
      r.status = StereoStatus::kOccluded;
      return;
    }
  }

  if (!nearest_cluster(out, r)) return;
  const float d = r.disparity_px;
  if (!(d >= cfg_.min_disparity_px)) {
    r.status = StereoStatus::kOutOfRange;
    return;
  }
  r.distance_m = static_cast<float>(cal_.depth_m(static_cast<double>(d)));
  r.status = StereoStatus::kOk;
}

BoxDepth BoxDepthEstimator::measure(const GreyView& left, const GreyView& right,
                                    const Detection& det, std::span<const Occluder> nearer) {
  BoxDepth r;
  last_ = DisparityView{};
  DisparityView out;
  if (!match_box(matcher_, left, right, det, reinterpret_cast<float*>(disp_.data),
                 disp_.step / sizeof(float), r, out)) {
    return r;
  }
  last_ = out;
  evaluate(r, out, nearer);
  return r;
}

// ---------------------------------------------------------------------------------------

StereoStatus ObstacleBand::init(const StereoCalibration& calibration, const BandConfig& config) {
  ready_ = false;
  if (calibration.check() != StereoStatus::kOk) return StereoStatus::kBadCalibration;
  if ((config.scale != 2 && config.scale != 4) || calibration.height_px < 2 * config.scale) {
    return StereoStatus::kBadInput;
  }
  const int sw = calibration.width_px / config.scale;
  if (sw > kMaxBandColumns || sw < 8 || config.min_support_px < 1 ||
      !(config.max_height_m > config.min_height_m) || !(config.min_disparity_px >= 0.0F)) {
    return StereoStatus::kBadInput;
  }
  cal_ = calibration;
  cfg_ = config;
  // Once, not per band pixel (sin and cos were 4 % of the depth stage).
  cos_pitch_ = std::cos(cal_.mount_pitch_rad);
  sin_pitch_ = std::sin(cal_.mount_pitch_rad);
  // The horizon row: where the floor disparity reaches 0.
  const double horizon = cal_.cy_px - cal_.fy_px * std::tan(cal_.mount_pitch_rad);
  top_ = clampi(static_cast<int>(std::floor(horizon)) - config.rows_above_horizon_px, 0,
                cal_.height_px - 2 * config.scale);
  top_ -= top_ % config.scale;  // so that scale × scale cells align with full-resolution rows
  const int sh = (cal_.height_px - top_) / config.scale;
  const StereoStatus s = matcher_.init(sw, config.matcher);
  if (s != StereoStatus::kOk) return s;
  small_l_.create(sh, sw, CV_8UC1);
  small_r_.create(sh, sw, CV_8UC1);
  disp_.create(sh, sw, CV_32FC1);
  mask_.create(sh, sw, CV_8UC1);
  column_z_.assign(static_cast<std::size_t>(sh), 0.0F);
  ready_ = true;
  return StereoStatus::kOk;
}

double ObstacleBand::floor_disparity_px(double v_px) const {
  const double k = (v_px - cal_.cy_px) / cal_.fy_px * cos_pitch_ + sin_pitch_;
  return cal_.fx_px * cal_.baseline_m * k / cal_.mount_height_m;
}

double ObstacleBand::height_above_floor_m(double v_px, double depth_m) const {
  // Ray through row v per unit depth drops k metres; the floor is mount_height below.
  const double k = (v_px - cal_.cy_px) / cal_.fy_px * cos_pitch_ + sin_pitch_;
  return cal_.mount_height_m - depth_m * k;
}

namespace {

// K × K box averages (rounded) of rows top + K·y .., columns K·x ..; K a constant, so the
// loops unroll.
template <int K>
void box_downscale(const GreyView& img, int top, cv::Mat& small) {
  constexpr int kHalf = K * K / 2;
  constexpr int kShift = K == 2 ? 2 : 4;
  static_assert(K == 2 || K == 4, "scale 2 or 4");
  const int sw = small.cols;
  for (int y = 0; y < small.rows; ++y) {
    std::uint8_t* s = small.ptr<std::uint8_t>(y);
    const std::uint8_t* rows[K];
    for (int dy = 0; dy < K; ++dy)
      rows[dy] = img.row(top + K * y + dy);
    for (int x = 0; x < sw; ++x) {
      int sum = kHalf;
      for (int dy = 0; dy < K; ++dy) {
        for (int dx = 0; dx < K; ++dx)
          sum += rows[dy][K * x + dx];
      }
      s[x] = static_cast<std::uint8_t>(sum >> kShift);
    }
  }
}

}  // namespace

// The band of both images at 1/scale (init allows 2 and 4).
void ObstacleBand::downscale(const GreyView& left, const GreyView& right) {
  if (cfg_.scale == 2) {
    box_downscale<2>(left, top_, small_l_);
    box_downscale<2>(right, top_, small_r_);
  } else {
    box_downscale<4>(left, top_, small_l_);
    box_downscale<4>(right, top_, small_r_);
  }
}

namespace {

// The depth that at least `support` of a column's floor pixels reach: the support-th
// largest of the depths added (0 with fewer). Keeps the `support` largest in a small
// sorted array: no allocation, bounded by kMaxFloorSupport.
constexpr std::size_t kMaxFloorSupport = 16;
class FloorReach {
 public:
  explicit FloorReach(int support)
      : k_(static_cast<std::size_t>(std::clamp(support, 1, static_cast<int>(kMaxFloorSupport)))) {}
  void add(float z_m) {
    if (n_ < k_) {
      std::size_t i = n_++;
      for (; i > 0 && top_[i - 1] > z_m; --i)
        top_[i] = top_[i - 1];
      top_[i] = z_m;
      return;
    }
    if (z_m <= top_[0]) return;
    std::size_t i = 0;  // drop the smallest, insert z_m in order
    for (; i + 1 < k_ && top_[i + 1] < z_m; ++i)
      top_[i] = top_[i + 1];
    top_[i] = z_m;
  }
  [[nodiscard]] float reach_m() const { return n_ >= k_ ? top_[0] : 0.0F; }

 private:
  std::size_t k_;
  std::size_t n_ = 0;
  std::array<float, kMaxFloorSupport> top_{};
};

}  // namespace

StereoStatus ObstacleBand::compute(const GreyView& left, const GreyView& right, BandResult& out) {
  out = BandResult{};
  if (!ready_) return out.status;
  out.status = StereoStatus::kBadInput;
  if (!left.valid() || !right.valid() || left.width_px != cal_.width_px ||
      left.height_px != cal_.height_px || right.width_px != cal_.width_px ||
      right.height_px != cal_.height_px) {
    return out.status;
  }
  const int sw = small_l_.cols;
  const int sh = small_l_.rows;
  downscale(left, right);
  const int k = cfg_.scale;
  const GreyView gl{small_l_.data, sw, sh, small_l_.step};
  const GreyView gr{small_r_.data, sw, sh, small_r_.step};
  const DisparityView dv{reinterpret_cast<float*>(disp_.data), sw, sh, disp_.step / sizeof(float)};
  MatchStats st;
  const StereoStatus s = matcher_.match(gl, gr, PixelRect{0, 0, sw - 1, sh - 1}, dv, &st);
  if (s != StereoStatus::kOk) {
    out.status = s;
    return s;
  }
  out.valid_px = st.valid;
  out.band_px = st.pixels;
  out.columns = sw;
  out.scale = k;
  out.top_row_px = top_;
  for (int y = 0; y < sh; ++y)
    std::fill_n(mask_.ptr<std::uint8_t>(y), sw, std::uint8_t{0});
  for (int x = 0; x < sw; ++x) {
    std::size_t n = 0;
    FloorReach floor(cfg_.min_floor_support_px);
    for (int y = 0; y < sh; ++y) {
      const float dh = dv.row(y)[x];
      if (dh <= 0.0F) continue;
      const double d_full = static_cast<double>(k) * static_cast<double>(dh);
      if (d_full < static_cast<double>(cfg_.min_disparity_px)) continue;
      const double z = cal_.depth_m(d_full);
      if (z > static_cast<double>(cfg_.max_range_m)) continue;
      const double v = static_cast<double>(top_ + k * y) + 0.5 * (k - 1);  // the cell's centre
      const double floor_d = floor_disparity_px(v);
      const double hgt = height_above_floor_m(v, z);
      if (floor_d > 0.0 && std::abs(hgt) < static_cast<double>(cfg_.min_height_m)) {
        floor.add(static_cast<float>(z));  // free floor seen at depth z
      }
      if (d_full < floor_d + static_cast<double>(cfg_.min_floor_margin_px)) continue;
      if (hgt < static_cast<double>(cfg_.min_height_m) ||
          hgt > static_cast<double>(cfg_.max_height_m)) {
        continue;
      }
      mask_.ptr<std::uint8_t>(y)[x] = 255;
      column_z_[n++] = static_cast<float>(z);
    }
    out.free_to_m[static_cast<std::size_t>(x)] = floor.reach_m();
    out.obstacle_px += static_cast<int>(n);
    if (n < static_cast<std::size_t>(cfg_.min_support_px)) continue;
    // Nearest distance that min_support pixels agree on: the first run of min_support
    // sorted depths spanning at most support_tolerance (isolated mismatches do not count).
    const auto m = static_cast<std::size_t>(cfg_.min_support_px - 1);
    std::sort(column_z_.begin(), column_z_.begin() + static_cast<std::ptrdiff_t>(n));
    for (std::size_t i = 0; i + m < n; ++i) {
      if (column_z_[i + m] <= column_z_[i] * (1.0F + cfg_.support_tolerance)) {
        out.nearest_m[static_cast<std::size_t>(x)] = column_z_[i + m];
        break;
      }
    }
  }
  out.status = StereoStatus::kOk;
  return out.status;
}

// ---------------------------------------------------------------------------------------

StereoStatus StereoDepth::init(const StereoCalibration& calibration,
                               const StereoDepthConfig& config) {
  ready_ = false;
  StereoStatus s = rectifier_.init(calibration);
  if (s != StereoStatus::kOk) return s;
  s = boxes_.init(calibration, config.box);
  if (s != StereoStatus::kOk) return s;
  s = band_.init(calibration, config.band);
  if (s != StereoStatus::kOk) return s;
  if (config.use_near_band) {
    s = near_band_.init(calibration, config.near_band);
    if (s != StereoStatus::kOk) return s;
  }
  cal_ = calibration;
  cfg_ = config;
  ready_ = true;
  return StereoStatus::kOk;
}

namespace {

void reset_frame(DepthMode mode, StereoFrameDepth& out) {
  out.box_count = 0;
  out.band = BandResult{};
  out.near_band = BandResult{};
  out.mode = mode;
}

}  // namespace

StereoStatus StereoDepth::process(const GreyView& left_raw, const GreyView& right_raw,
                                  const Detections& detections, StereoFrameDepth& out) {
  reset_frame(cfg_.mode, out);
  if (!ready_) {
    out.status = StereoStatus::kNotInitialised;
    return out.status;
  }
  out.status = rectifier_.rectify(left_raw, right_raw, rect_l_, rect_r_);
  if (out.status != StereoStatus::kOk) return out.status;
  measure_boxes(detections, out);
  measure_bands(out);
  return out.status;
}

StereoStatus StereoDepth::begin_rectified(const GreyView& left, const GreyView& right,
                                          StereoFrameDepth& out) {
  reset_frame(cfg_.mode, out);
  rect_l_ = GreyView{};
  rect_r_ = GreyView{};
  if (!ready_) {
    out.status = StereoStatus::kNotInitialised;
  } else if (!left.valid() || !right.valid() || left.width_px != cal_.width_px ||
             left.height_px != cal_.height_px || right.width_px != cal_.width_px ||
             right.height_px != cal_.height_px) {
    out.status = StereoStatus::kBadInput;
  } else {
    rect_l_ = left;
    rect_r_ = right;
    out.status = StereoStatus::kOk;
  }
  return out.status;
}

void StereoDepth::measure_boxes(const Detections& detections, StereoFrameDepth& out) {
  if (out.status != StereoStatus::kOk) return;
  out.box_count = boxes_.measure_frame(rect_l_, rect_r_, detections, out.boxes);
}

std::size_t StereoDepth::begin_boxes(const Detections& detections, const StereoFrameDepth& out) {
  if (out.status != StereoStatus::kOk) return 0;
  return boxes_.begin_frame(rect_l_, rect_r_, detections);
}

void StereoDepth::finish_boxes(StereoFrameDepth& out) {
  if (out.status != StereoStatus::kOk) return;
  out.box_count = boxes_.finish_frame(out.boxes);
}

void StereoDepth::measure_bands(StereoFrameDepth& out) {
  if (out.status != StereoStatus::kOk || cfg_.mode != DepthMode::kFused) return;
  band_.compute(rect_l_, rect_r_, out.band);
  if (cfg_.use_near_band) near_band_.compute(rect_l_, rect_r_, out.near_band);
}

void accumulate_sectors(const StereoFrameDepth& frame, const Detections& detections,
                        control::SectorAccumulator& sectors) {
  const std::size_t n = std::min({frame.box_count, detections.count, kMaxDetections});
  for (std::size_t i = 0; i < n; ++i) {
    if (!frame.boxes[i].ok()) continue;
    const Detection& d = detections.items[i];
    sectors.add(static_cast<double>(d.x0), static_cast<double>(d.x1),
                static_cast<double>(frame.boxes[i].distance_m));
  }
  if (frame.mode != DepthMode::kFused) return;
  for (const BandResult* b : {&frame.band, &frame.near_band}) {
    if (b->status != StereoStatus::kOk) continue;
    for (int c = 0; c < b->columns && c < kMaxBandColumns; ++c) {
      const float z = b->nearest_m[static_cast<std::size_t>(c)];
      if (z <= 0.0F) continue;
      sectors.add(static_cast<double>(b->column_left_px(c)),
                  static_cast<double>(b->column_right_px(c)), static_cast<double>(z));
    }
  }
}

}  // namespace parallax::perception
