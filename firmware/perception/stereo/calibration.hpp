// Stereo camera calibration and rectification.
//
// A StereoCalibration holds, per eye, the raw pinhole intrinsics, the distortion
// (OpenCV's plumb-bob k1 k2 p1 p2 k3) and the rectifying rotation R (raw camera frame →
// rectified frame), plus the rectified pinhole shared by both eyes, the baseline and the
// camera's mount (height above the floor, pitch) that the floor model of the lower band
// needs. The file format (models/camera_*.yaml) is a flat YAML subset, documented in
// models/README.md; parse_calibration() reads it at start-up (allocates, init only).
//
// The Rectifier turns it into cv::remap maps (fixed-point CV_16SC2 + CV_16UC1 via
// cv::convertMaps, from float maps equal to what cv::initUndistortRectifyMap would produce,
// computed here because calib3d is not allowed in the firmware) once at init, and
// rectifies each frame into buffers it owns. cv::remap (OpenCV 4.6) allocates a block
// buffer on every INTER_LINEAR call, so the default backend applies the same maps with the
// same fixed-point arithmetic in a loop of its own (bit-exact with cv::remap, tested);
// rectify() then does not allocate (verified by tests/unit/stereo with HeapRegion).
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "firmware/config/robot_params.hpp"
#include "firmware/perception/stereo/stereo_types.hpp"

namespace parallax::perception {

struct EyeCalibration {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  std::array<double, 5> distortion{};              // k1 k2 p1 p2 k3
  std::array<double, 9> rectify_rotation{1, 0, 0,  // row-major, raw → rectified
                                         0, 1, 0, 0, 0, 1};
};

struct StereoCalibration {
  int width_px = 0;
  int height_px = 0;
  // Rectified pinhole (both eyes): u = fx·X/Z + cx, right eye at +baseline along x.
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double baseline_m = 0.0;
  double mount_height_m = 0.0;   // left eye's optical centre above the floor
  double mount_pitch_rad = 0.0;  // positive pitches the camera down
  EyeCalibration left{};
  EyeCalibration right{};

  // The simulated camera: already rectified, no distortion (the renderer's StereoRig:
  // square pixels, principal point at the image centre ((W−1)/2, (H−1)/2)).
  static StereoCalibration identity(const config::StereoCamera& camera);
  // This calibration after rectification: both eyes the shared rectified pinhole, without
  // distortion or rotation (for stages that get images already rectified).
  [[nodiscard]] StereoCalibration rectified() const;
  [[nodiscard]] StereoStatus check() const;  // kOk or kBadCalibration
  [[nodiscard]] bool is_identity() const;    // maps would be the identity
  // Disparity of a point at depth Z: fx·T/Z.
  [[nodiscard]] double disparity_px(double depth_m) const { return fx_px * baseline_m / depth_m; }
  [[nodiscard]] double depth_m(double disparity_px) const {
    return fx_px * baseline_m / disparity_px;
  }
};

// Parses the text of a calibration file (format parallax-stereo-calib/1). On failure
// returns kBadCalibration and writes a one-line reason to `error` (if not null).
StereoStatus parse_calibration(const char* text, StereoCalibration& out,
                               std::array<char, 128>* error = nullptr);
// Reads and parses a file (init only).
StereoStatus load_calibration(const char* path, StereoCalibration& out,
                              std::array<char, 128>* error = nullptr);

// How rectify() samples: both use the same fixed-point maps (what cv::convertMaps makes
// for cv::remap: integer pixel + 5-bit fraction per axis, 15-bit bilinear weights).
enum class RemapBackend : std::uint8_t {
  kFixedPoint,  // this library's loop: bit-exact with cv::remap (tested), never allocates
  kOpenCv,      // cv::remap itself; OpenCV 4.6 allocates a 64 KiB block buffer per call
};

class Rectifier {
 public:
  // Builds the maps and the output images. Allocates; call once. With
  // opencv_single_thread (the default) it calls cv::setNumThreads(1), process-wide: with
  // OpenCV's thread pool cv::remap allocates on every call and competes with the
  // firmware's rate-monotonic tasks.
  StereoStatus init(const StereoCalibration& calibration, bool opencv_single_thread = true,
                    RemapBackend backend = RemapBackend::kFixedPoint);
  // Remaps a raw pair into the rectified pair (views into this object, valid until the
  // next call). Inputs must be calibration-sized. No allocation.
  StereoStatus rectify(const GreyView& left_raw, const GreyView& right_raw, GreyView& left,
                       GreyView& right);

  [[nodiscard]] bool initialised() const { return !left_out_.empty(); }
  // The remap maps of one eye (tests, tools): CV_16SC2 integer part, CV_16UC1 fraction.
  [[nodiscard]] const cv::Mat& map_xy(bool left_eye) const { return left_eye ? lmap1_ : rmap1_; }
  [[nodiscard]] const cv::Mat& map_frac(bool left_eye) const { return left_eye ? lmap2_ : rmap2_; }

 private:
  RemapBackend backend_ = RemapBackend::kFixedPoint;
  cv::Mat lmap1_, lmap2_, rmap1_, rmap2_;
  cv::Mat left_out_, right_out_;
};

// Fills float maps (CV_32FC1 each, w×h) for one eye: the raw pixel each rectified pixel
// samples (what cv::initUndistortRectifyMap computes). Exposed for tests.
void build_rectify_maps(const StereoCalibration& calibration, const EyeCalibration& eye,
                        cv::Mat& map_x, cv::Mat& map_y);

}  // namespace parallax::perception
