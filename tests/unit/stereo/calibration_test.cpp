// Calibration file parsing and rectification maps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/perception/stereo/calibration.hpp"

namespace parallax::perception {
namespace {

TEST(Calibration, SimFileIsTheIdentityOfTheConfiguredCamera) {
  StereoCalibration c;
  std::array<char, 128> err{};
  ASSERT_EQ(load_calibration(PARALLAX_MODELS_DIR "/camera_sim.yaml", c, &err), StereoStatus::kOk)
      << err.data();
  const StereoCalibration id = StereoCalibration::identity(config::StereoCamera{});
  EXPECT_EQ(c.width_px, 320);
  EXPECT_EQ(c.height_px, 240);
  EXPECT_NEAR(c.fx_px, id.fx_px, 1e-9);
  EXPECT_NEAR(c.cx_px, id.cx_px, 1e-12);
  EXPECT_NEAR(c.baseline_m, 0.12, 1e-12);
  EXPECT_NEAR(c.mount_height_m, 0.25, 1e-12);
  EXPECT_TRUE(c.is_identity());
}

TEST(Calibration, RejectsBadFiles) {
  StereoCalibration c;
  std::array<char, 128> err{};
  EXPECT_EQ(load_calibration("/nonexistent/camera.yaml", c, &err), StereoStatus::kBadCalibration);
  EXPECT_EQ(parse_calibration("format: something-else\n", c, &err), StereoStatus::kBadCalibration);
  EXPECT_EQ(parse_calibration("format: parallax-stereo-calib/1\nwidth_px: 320\n", c, &err),
            StereoStatus::kBadCalibration);  // missing keys
  EXPECT_NE(std::strlen(err.data()), 0U);
  std::string good =
      "format: parallax-stereo-calib/1\nwidth_px: 320\nheight_px: 240\nfx_px: 200\nfy_px: 200\n"
      "cx_px: 160\ncy_px: 120\nbaseline_m: 0.1\nmount_height_m: 0.2\nmount_pitch_rad: 0\n"
      "left_intrinsics_px: [200, 200, 160, 120]\nright_intrinsics_px: [200, 200, 160, 120]\n";
  EXPECT_EQ(parse_calibration(good.c_str(), c, &err), StereoStatus::kOk) << err.data();
  EXPECT_EQ(parse_calibration((good + "baseline_m: -1\n").c_str(), c, &err),
            StereoStatus::kBadCalibration);
  EXPECT_EQ(
      parse_calibration((good + "left_rectify_rotation: [1,0,0,0,2,0,0,0,1]\n").c_str(), c, &err),
      StereoStatus::kBadCalibration);  // not a rotation
  EXPECT_EQ(parse_calibration((good + "left_distortion: [0, 0, x, 0, 0]\n").c_str(), c, &err),
            StereoStatus::kBadCalibration);
  EXPECT_EQ(parse_calibration((good + "colour: blue\n").c_str(), c, &err),
            StereoStatus::kBadCalibration);
}

TEST(Rectifier, IdentityMapsReproduceTheInput) {
  const StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  Rectifier r;
  ASSERT_EQ(r.init(c), StereoStatus::kOk);
  std::vector<std::uint8_t> img(320 * 240);
  for (std::size_t i = 0; i < img.size(); ++i)
    img[i] = static_cast<std::uint8_t>((i * 37) % 251);
  const GreyView in{img.data(), 320, 240, 320};
  GreyView l;
  GreyView rr;
  ASSERT_EQ(r.rectify(in, in, l, rr), StereoStatus::kOk);
  for (int y = 0; y < 240; ++y) {
    ASSERT_EQ(std::memcmp(l.row(y), in.row(y), 320), 0) << "row " << y;
    ASSERT_EQ(std::memcmp(rr.row(y), in.row(y), 320), 0) << "row " << y;
  }
  EXPECT_EQ(r.rectify(GreyView{img.data(), 100, 100, 100}, in, l, rr), StereoStatus::kBadInput);
}

TEST(Rectifier, ShiftedPrincipalPointShiftsTheImage) {
  StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  c.left.cx_px += 3.0;  // the raw left image's centre is 3 px further right
  c.right.cy_px -= 2.0;
  Rectifier r;
  ASSERT_EQ(r.init(c), StereoStatus::kOk);
  std::vector<std::uint8_t> img(320 * 240);
  for (std::size_t i = 0; i < img.size(); ++i)
    img[i] = static_cast<std::uint8_t>((i * 37) % 251);
  const GreyView in{img.data(), 320, 240, 320};
  GreyView l;
  GreyView rr;
  ASSERT_EQ(r.rectify(in, in, l, rr), StereoStatus::kOk);
  EXPECT_EQ(l.row(100)[50], in.row(100)[53]);
  EXPECT_EQ(rr.row(100)[50], in.row(98)[50]);
}

TEST(Rectifier, FixedPointBackendIsBitExactWithCvRemap) {
  StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  c.left.distortion = {-0.25, 0.07, 0.001, -0.002, 0.0};
  c.left.cx_px += 2.3;
  c.right.distortion = {0.1, -0.02, 0.0, 0.0, 0.0};
  const double a = 0.02;  // small rotation about y
  c.right.rectify_rotation = {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
  Rectifier mine;
  Rectifier ocv;
  ASSERT_EQ(mine.init(c, true, RemapBackend::kFixedPoint), StereoStatus::kOk);
  ASSERT_EQ(ocv.init(c, true, RemapBackend::kOpenCv), StereoStatus::kOk);
  std::vector<std::uint8_t> img(320 * 240);
  for (std::size_t i = 0; i < img.size(); ++i) {
    img[i] = static_cast<std::uint8_t>((i * 7919U + (i / 320) * 31U) % 256U);
  }
  const GreyView in{img.data(), 320, 240, 320};
  GreyView l1, r1, l2, r2;
  ASSERT_EQ(mine.rectify(in, in, l1, r1), StereoStatus::kOk);
  ASSERT_EQ(ocv.rectify(in, in, l2, r2), StereoStatus::kOk);
  int diff = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      diff += l1.row(y)[x] != l2.row(y)[x];
      diff += r1.row(y)[x] != r2.row(y)[x];
    }
  }
  EXPECT_EQ(diff, 0);
}

TEST(Rectifier, DistortionMapsMatchThePlumbBobModel) {
  StereoCalibration c = StereoCalibration::identity(config::StereoCamera{});
  c.left.distortion = {-0.2, 0.05, 0.0, 0.0, 0.0};
  cv::Mat mx;
  cv::Mat my;
  build_rectify_maps(c, c.left, mx, my);
  // Corner pixel: x = (0 − 159.5)/fx, y = (0 − 119.5)/fy, r² = x² + y².
  const double x = -159.5 / c.fx_px;
  const double y = -119.5 / c.fy_px;
  const double r2 = x * x + y * y;
  const double f = 1.0 - 0.2 * r2 + 0.05 * r2 * r2;
  EXPECT_NEAR(mx.at<float>(0, 0), c.fx_px * x * f + 159.5, 1e-3);
  EXPECT_NEAR(my.at<float>(0, 0), c.fy_px * y * f + 119.5, 1e-3);
  EXPECT_NEAR(mx.at<float>(120, 160), 160.0, 1e-3);  // near the centre: almost no change
}

}  // namespace
}  // namespace parallax::perception
