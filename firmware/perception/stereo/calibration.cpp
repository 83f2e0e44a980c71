#include "firmware/perception/stereo/calibration.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "firmware/perception/stereo/remap_pixel.hpp"

namespace parallax::perception {

namespace {

constexpr const char* kFormat = "parallax-stereo-calib/1";

void set_error(std::array<char, 128>* error, const char* what, const std::string& key) {
  if (error != nullptr) std::snprintf(error->data(), error->size(), "%s: %s", what, key.c_str());
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// "1.5" or "[1, 2, 3]" → numbers; false on anything else.
bool parse_numbers(const std::string& value, std::vector<double>& out) {
  out.clear();
  std::string v = trim(value);
  if (v.empty()) return false;
  const bool list = v.front() == '[';
  if (list) {
    if (v.back() != ']') return false;
    v = v.substr(1, v.size() - 2);
  }
  std::size_t pos = 0;
  while (pos <= v.size()) {
    const auto comma = v.find(',', pos);
    const std::string item =
        trim(v.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (item.empty()) return false;
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(x)) return false;
    out.push_back(x);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return list || out.size() == 1;
}

enum class KeyStatus { kOk, kUnknownKey, kBadValue };

// Stores the numbers of one numeric key in c; `required` counts the required keys seen.
KeyStatus assign_key(const std::string& key, const std::vector<double>& nums, StereoCalibration& c,
                     int& required) {
  auto scalar = [&](double& dst) {
    if (nums.size() != 1) return false;
    dst = nums[0];
    ++required;
    return true;
  };
  auto array = [&](double* dst, std::size_t n) {
    if (nums.size() != n) return false;
    for (std::size_t i = 0; i < n; ++i)
      dst[i] = nums[i];
    return true;
  };
  double tmp = 0.0;
  bool ok = true;
  if (key == "width_px" || key == "height_px") {
    ok = scalar(tmp) && tmp == std::floor(tmp) && tmp > 0 && tmp <= 4096;
    if (ok) (key == "width_px" ? c.width_px : c.height_px) = static_cast<int>(tmp);
  } else if (key == "fx_px") {
    ok = scalar(c.fx_px);
  } else if (key == "fy_px") {
    ok = scalar(c.fy_px);
  } else if (key == "cx_px") {
    ok = scalar(c.cx_px);
  } else if (key == "cy_px") {
    ok = scalar(c.cy_px);
  } else if (key == "baseline_m") {
    ok = scalar(c.baseline_m);
  } else if (key == "mount_height_m") {
    ok = scalar(c.mount_height_m);
  } else if (key == "mount_pitch_rad") {
    ok = scalar(c.mount_pitch_rad);
  } else if (key == "left_intrinsics_px" || key == "right_intrinsics_px") {
    EyeCalibration& e = key[0] == 'l' ? c.left : c.right;
    double k[4];
    ok = array(k, 4);
    if (ok) {
      e.fx_px = k[0];
      e.fy_px = k[1];
      e.cx_px = k[2];
      e.cy_px = k[3];
      ++required;
    }
  } else if (key == "left_distortion" || key == "right_distortion") {
    ok = array((key[0] == 'l' ? c.left : c.right).distortion.data(), 5);
  } else if (key == "left_rectify_rotation" || key == "right_rectify_rotation") {
    ok = array((key[0] == 'l' ? c.left : c.right).rectify_rotation.data(), 9);
  } else {
    return KeyStatus::kUnknownKey;
  }
  return ok ? KeyStatus::kOk : KeyStatus::kBadValue;
}

}  // namespace

StereoCalibration StereoCalibration::identity(const config::StereoCamera& camera) {
  StereoCalibration c;
  c.width_px = camera.width_px;
  c.height_px = camera.height_px;
  c.fx_px = camera.fx_px();
  c.fy_px = c.fx_px;
  c.cx_px = camera.cx_px();
  c.cy_px = camera.cy_px();
  c.baseline_m = camera.baseline_m;
  c.mount_height_m = camera.mount_height_m;
  c.mount_pitch_rad = camera.mount_pitch_rad;
  return c.rectified();
}

StereoCalibration StereoCalibration::rectified() const {
  StereoCalibration r = *this;
  for (EyeCalibration* e : {&r.left, &r.right}) {
    *e = EyeCalibration{};
    e->fx_px = fx_px;
    e->fy_px = fy_px;
    e->cx_px = cx_px;
    e->cy_px = cy_px;
  }
  return r;
}

StereoStatus StereoCalibration::check() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (width_px <= 0 || height_px <= 0 || width_px > 4096 || height_px > 4096) {
    return StereoStatus::kBadCalibration;
  }
  if (!pos(fx_px) || !pos(fy_px) || !pos(baseline_m) || !pos(mount_height_m) ||
      !std::isfinite(cx_px) || !std::isfinite(cy_px) || !std::isfinite(mount_pitch_rad) ||
      std::fabs(mount_pitch_rad) > 1.2) {
    return StereoStatus::kBadCalibration;
  }
  for (const EyeCalibration* e : {&left, &right}) {
    if (!pos(e->fx_px) || !pos(e->fy_px) || !std::isfinite(e->cx_px) || !std::isfinite(e->cy_px)) {
      return StereoStatus::kBadCalibration;
    }
    for (double v : e->distortion) {
      if (!std::isfinite(v)) return StereoStatus::kBadCalibration;
    }
    // R must be a rotation: R·Rᵀ = I within 1e-6.
    const auto& r = e->rectify_rotation;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        double s = 0.0;
        for (int k = 0; k < 3; ++k)
          s += r[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(k)] *
               r[3 * static_cast<std::size_t>(j) + static_cast<std::size_t>(k)];
        if (!std::isfinite(s) || std::fabs(s - (i == j ? 1.0 : 0.0)) > 1e-6) {
          return StereoStatus::kBadCalibration;
        }
      }
    }
  }
  return StereoStatus::kOk;
}

bool StereoCalibration::is_identity() const {
  for (const EyeCalibration* e : {&left, &right}) {
    if (e->fx_px != fx_px || e->fy_px != fy_px || e->cx_px != cx_px || e->cy_px != cy_px) {
      return false;
    }
    for (double v : e->distortion) {
      if (v != 0.0) return false;
    }
    for (int i = 0; i < 9; ++i) {
      if (e->rectify_rotation[static_cast<std::size_t>(i)] != ((i % 4) == 0 ? 1.0 : 0.0)) {
        return false;
      }
    }
  }
  return true;
}

StereoStatus parse_calibration(const char* text, StereoCalibration& out,
                               std::array<char, 128>* error) {
  if (error != nullptr) (*error)[0] = '\0';
  if (text == nullptr) {
    set_error(error, "no text", "");
    return StereoStatus::kBadCalibration;
  }
  StereoCalibration c;
  bool have_format = false;
  int required = 0;  // counts the required scalar keys seen
  std::vector<double> nums;
  const std::string all(text);
  std::size_t pos = 0;
  while (pos < all.size()) {
    const auto nl = all.find('\n', pos);
    std::string line = all.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? all.size() : nl + 1;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      set_error(error, "line without ':'", line);
      return StereoStatus::kBadCalibration;
    }
    const std::string key = trim(line.substr(0, colon));
    const std::string value = trim(line.substr(colon + 1));
    if (key == "format") {
      if (value != kFormat) {
        set_error(error, "unsupported format", value);
        return StereoStatus::kBadCalibration;
      }
      have_format = true;
      continue;
    }
    if (key == "name") continue;
    if (!parse_numbers(value, nums)) {
      set_error(error, "bad number(s) for", key);
      return StereoStatus::kBadCalibration;
    }
    switch (assign_key(key, nums, c, required)) {
      case KeyStatus::kOk:
        break;
      case KeyStatus::kUnknownKey:
        set_error(error, "unknown key", key);
        return StereoStatus::kBadCalibration;
      case KeyStatus::kBadValue:
        set_error(error, "wrong value count or range for", key);
        return StereoStatus::kBadCalibration;
    }
  }
  // width, height, fx, fy, cx, cy, baseline, mount height, pitch, 2 × intrinsics.
  if (!have_format || required != 11) {
    set_error(error,
              "missing keys (format, sizes, rectified pinhole, baseline, mount, "
              "intrinsics are required)",
              "");
    return StereoStatus::kBadCalibration;
  }
  if (c.check() != StereoStatus::kOk) {
    set_error(error, "inconsistent values (non-positive focal/baseline/height or R not a rotation)",
              "");
    return StereoStatus::kBadCalibration;
  }
  out = c;
  return StereoStatus::kOk;
}

StereoStatus load_calibration(const char* path, StereoCalibration& out,
                              std::array<char, 128>* error) {
  std::FILE* f = path != nullptr ? std::fopen(path, "rb") : nullptr;
  if (f == nullptr) {
    set_error(error, "cannot open", path != nullptr ? path : "(null)");
    return StereoStatus::kBadCalibration;
  }
  std::string text;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0 && text.size() < (1U << 20)) {
    text.append(buf, n);
  }
  std::fclose(f);
  return parse_calibration(text.c_str(), out, error);
}

void build_rectify_maps(const StereoCalibration& c, const EyeCalibration& e, cv::Mat& map_x,
                        cv::Mat& map_y) {
  map_x.create(c.height_px, c.width_px, CV_32FC1);
  map_y.create(c.height_px, c.width_px, CV_32FC1);
  const auto& r = e.rectify_rotation;
  const auto& k = e.distortion;
  for (int v = 0; v < c.height_px; ++v) {
    auto* mx = map_x.ptr<float>(v);
    auto* my = map_y.ptr<float>(v);
    for (int u = 0; u < c.width_px; ++u) {
      // Rectified ray, back into the raw camera frame (Rᵀ), then distort and project.
      const double xr = (u - c.cx_px) / c.fx_px;
      const double yr = (v - c.cy_px) / c.fy_px;
      const double X = r[0] * xr + r[3] * yr + r[6];
      const double Y = r[1] * xr + r[4] * yr + r[7];
      const double Z = r[2] * xr + r[5] * yr + r[8];
      const double x = X / Z;
      const double y = Y / Z;
      const double r2 = x * x + y * y;
      const double radial = 1.0 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
      const double xd = x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
      const double yd = y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
      mx[u] = static_cast<float>(e.fx_px * xd + e.cx_px);
      my[u] = static_cast<float>(e.fy_px * yd + e.cy_px);
    }
  }
}

namespace {

// cv::remap INTER_LINEAR with BORDER_REPLICATE, bit-exact (remap_pixel.hpp): AVX2 rows when
// the CPU has it, else remap_pixel per pixel.
void remap_fixed(const GreyView& src, const cv::Mat& map_xy, const cv::Mat& map_frac,
                 cv::Mat& dst) {
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
#endif
  for (int y = 0; y < dst.rows; ++y) {
    const auto* xy = map_xy.ptr<std::int16_t>(y);
    const auto* fr = map_frac.ptr<std::uint16_t>(y);
    std::uint8_t* out = dst.ptr<std::uint8_t>(y);
#if defined(__x86_64__)
    if (avx2) {
      remap_detail::remap_row_avx2(src.data, src.stride_bytes, src.width_px, src.height_px, xy, fr,
                                   dst.cols, out);
      continue;
    }
#endif
    for (int x = 0; x < dst.cols; ++x) {
      out[x] = remap_detail::remap_pixel(src.data, src.stride_bytes, src.width_px, src.height_px,
                                         xy[2 * x], xy[2 * x + 1], fr[x]);
    }
  }
}

}  // namespace

StereoStatus Rectifier::init(const StereoCalibration& calibration, bool opencv_single_thread,
                             RemapBackend backend) {
  backend_ = backend;
  left_out_.release();
  if (calibration.check() != StereoStatus::kOk) return StereoStatus::kBadCalibration;
  cv::Mat mx;
  cv::Mat my;
  build_rectify_maps(calibration, calibration.left, mx, my);
  cv::convertMaps(mx, my, lmap1_, lmap2_, CV_16SC2);
  build_rectify_maps(calibration, calibration.right, mx, my);
  cv::convertMaps(mx, my, rmap1_, rmap2_, CV_16SC2);
  right_out_.create(calibration.height_px, calibration.width_px, CV_8UC1);
  left_out_.create(calibration.height_px, calibration.width_px, CV_8UC1);
  // Warm-up: anything OpenCV sets up lazily on the first remap happens here.
  // OpenCV's worker pool allocates a job per parallel call (measured: 8 allocations per
  // rectified pair with the default pool), and the firmware schedules its own threads.
  if (opencv_single_thread) cv::setNumThreads(1);
  left_out_.setTo(0);
  cv::Mat tmp = left_out_.clone();
  cv::remap(tmp, left_out_, lmap1_, lmap2_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return StereoStatus::kOk;
}

StereoStatus Rectifier::rectify(const GreyView& left_raw, const GreyView& right_raw, GreyView& left,
                                GreyView& right) {
  if (!initialised()) return StereoStatus::kNotInitialised;
  if (!left_raw.valid() || !right_raw.valid() || left_raw.width_px != left_out_.cols ||
      left_raw.height_px != left_out_.rows || right_raw.width_px != left_out_.cols ||
      right_raw.height_px != left_out_.rows) {
    return StereoStatus::kBadInput;
  }
  // Headers over the caller's memory: no allocation, no copy.
  const cv::Mat lin(left_raw.height_px, left_raw.width_px, CV_8UC1,
                    const_cast<std::uint8_t*>(left_raw.data), left_raw.stride_bytes);
  const cv::Mat rin(right_raw.height_px, right_raw.width_px, CV_8UC1,
                    const_cast<std::uint8_t*>(right_raw.data), right_raw.stride_bytes);
  if (backend_ == RemapBackend::kOpenCv) {
    cv::remap(lin, left_out_, lmap1_, lmap2_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::remap(rin, right_out_, rmap1_, rmap2_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  } else {
    remap_fixed(left_raw, lmap1_, lmap2_, left_out_);
    remap_fixed(right_raw, rmap1_, rmap2_, right_out_);
  }
  left = GreyView{left_out_.data, left_out_.cols, left_out_.rows, left_out_.step};
  right = GreyView{right_out_.data, right_out_.cols, right_out_.rows, right_out_.step};
  return StereoStatus::kOk;
}

}  // namespace parallax::perception
