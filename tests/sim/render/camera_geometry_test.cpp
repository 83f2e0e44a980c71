// The rig's geometry: defaults from config, projection inverting pixel rays at any pitch,
// the right eye one baseline to the right, and disparity = f·T/Z for any world point.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <stdexcept>

#include "sim_hal/render/stereo_renderer.hpp"
#include "sim_hal/render/stereo_rig.hpp"

namespace parallax::sim {
namespace {

TEST(StereoRig, DefaultsComeFromConfig) {
  const config::StereoCamera c{};
  const StereoRig r = StereoRig::from_config(c);
  EXPECT_EQ(r.width_px, 320);
  EXPECT_EQ(r.height_px, 240);
  EXPECT_DOUBLE_EQ(r.fx_px, c.fx_px());
  EXPECT_NEAR(r.fx_px, 160.0 / std::tan(35.0 * std::numbers::pi / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(r.fy_px, r.fx_px);
  EXPECT_DOUBLE_EQ(r.cx_px, 159.5);
  EXPECT_DOUBLE_EQ(r.cy_px, 119.5);
  EXPECT_DOUBLE_EQ(r.baseline_m, 0.12);
  EXPECT_DOUBLE_EQ(r.mount_height_m, 0.25);
  EXPECT_DOUBLE_EQ(r.mount_forward_m, c.mount_forward_m);
}

TEST(StereoRig, EyesSitOnTheMountOneBaselineApart) {
  StereoRig r;
  r.mount_forward_m = 0.1;
  const Pose2d robot{1.0, 2.0, 0.7};
  const EyePose l = eye_pose(r, robot, Eye::kLeft);
  const EyePose rr = eye_pose(r, robot, Eye::kRight);
  EXPECT_NEAR(l.x_m, 1.0 + 0.1 * std::cos(0.7), 1e-12);
  EXPECT_NEAR(l.y_m, 2.0 + 0.1 * std::sin(0.7), 1e-12);
  EXPECT_DOUBLE_EQ(l.z_m, 0.25);
  // Right of a robot heading θ is (sin θ, −cos θ).
  EXPECT_NEAR(rr.x_m - l.x_m, 0.12 * std::sin(0.7), 1e-12);
  EXPECT_NEAR(rr.y_m - l.y_m, -0.12 * std::cos(0.7), 1e-12);
}

class PitchedRig : public ::testing::TestWithParam<double> {};

TEST_P(PitchedRig, ProjectionInvertsPixelRays) {
  StereoRig r;
  r.mount_pitch_rad = GetParam();
  const EyePose eye = eye_pose(r, {0.5, 0.5, -0.4}, Eye::kLeft);
  for (double u : {0.0, 37.5, 159.5, 300.0, 319.0}) {
    for (double v : {0.0, 60.25, 119.5, 239.0}) {
      for (double t : {0.3, 2.0, 7.5}) {
        const Eigen::Vector3d p =
            Eigen::Vector3d(eye.x_m, eye.y_m, eye.z_m) + t * pixel_ray(r, eye.yaw_rad, u, v);
        double pu = 0.0;
        double pv = 0.0;
        double z = 0.0;
        ASSERT_TRUE(project(r, eye, p, pu, pv, z));
        EXPECT_NEAR(pu, u, 1e-9);
        EXPECT_NEAR(pv, v, 1e-9);
        EXPECT_NEAR(z, t, 1e-12);
      }
    }
  }
}

TEST_P(PitchedRig, PositivePitchLooksDown) {
  StereoRig r;
  r.mount_pitch_rad = GetParam();
  const Eigen::Vector3d axis = pixel_ray(r, 0.0, r.cx_px, r.cy_px);
  EXPECT_NEAR(axis.z(), -std::sin(GetParam()), 1e-12);
  EXPECT_NEAR(axis.x(), std::cos(GetParam()), 1e-12);
}

TEST_P(PitchedRig, DisparityIsFocalTimesBaselineOverDepth) {
  StereoRig r;
  r.mount_pitch_rad = GetParam();
  const Pose2d robot{2.0, 1.0, 1.1};
  const EyePose l = eye_pose(r, robot, Eye::kLeft);
  const EyePose rr = eye_pose(r, robot, Eye::kRight);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(2.3, 3.0, 0.0), Eigen::Vector3d(1.0, 4.0, 1.2),
                                   Eigen::Vector3d(2.6, 1.9, 0.4)}) {
    double ul = 0, vl = 0, zl = 0, ur = 0, vr = 0, zr = 0;
    ASSERT_TRUE(project(r, l, p, ul, vl, zl));
    ASSERT_TRUE(project(r, rr, p, ur, vr, zr));
    EXPECT_NEAR(vl, vr, 1e-9) << "rectified: same row in both eyes";
    EXPECT_NEAR(zl, zr, 1e-12);
    EXPECT_NEAR(ul - ur, r.disparity_px(zl), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Pitches, PitchedRig, ::testing::Values(0.0, 0.3, -0.2));

TEST(StereoRenderer, RejectsUnusableRigs) {
  StereoRig r;
  EXPECT_NO_THROW(StereoRenderer{r});
  for (auto bad :
       {+[](StereoRig& x) { x.width_px = 0; }, +[](StereoRig& x) { x.height_px = 5000; },
        +[](StereoRig& x) { x.fx_px = 0.0; }, +[](StereoRig& x) { x.mount_height_m = 0.0; },
        +[](StereoRig& x) { x.mount_pitch_rad = 1.6; }}) {
    StereoRig b = r;
    bad(b);
    EXPECT_THROW(StereoRenderer{b}, std::invalid_argument);
  }
}

}  // namespace
}  // namespace parallax::sim
