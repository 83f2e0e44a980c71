// Geometry of the simulated stereo camera: a rectified pinhole pair on the robot.
//
// Both eyes share the intrinsics (fx, fy, cx, cy) and orientation; the right eye sits
// `baseline_m` to the right of the left one along the image x axis, so a point at depth Z
// appears fx·T/Z pixels further left in the right image (u_right = u_left − fx·T/Z).
//
// Frames: camera x right, y down, z along the optical axis (OpenCV). The left eye's centre
// is the robot pose moved `mount_forward_m` ahead and lifted `mount_height_m`; the camera
// is pitched down by `mount_pitch_rad` about its x axis (pitch keeps the pair rectified,
// the baseline stays horizontal). Pixel centres are at integer coordinates, so the default
// principal point of a W×H image is ((W−1)/2, (H−1)/2).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "firmware/config/robot_params.hpp"
#include "sim_hal/world/world.hpp"

namespace parallax::sim {

// The simulator's robot takes its rig from the robot description (from_config, SimRobot);
// the defaults here are the default robot's camera, the intrinsics rounded (the geometry
// tests use them as a plain rig).
struct StereoRig {
  int width_px = config::kDefaultRobot.camera.width_px;
  int height_px = config::kDefaultRobot.camera.height_px;
  double fx_px = 228.5;
  double fy_px = 228.5;
  double cx_px = 159.5;
  double cy_px = 119.5;
  double baseline_m = config::kDefaultRobot.camera.baseline_m;
  double mount_height_m = config::kDefaultRobot.camera.mount_height_m;
  double mount_forward_m = config::kDefaultRobot.camera.mount_forward_m;
  double mount_pitch_rad = config::kDefaultRobot.camera.mount_pitch_rad;  // + pitches down

  // Square pixels, centred principal point, focal length from the horizontal FOV.
  static StereoRig from_config(const config::StereoCamera& c);

  [[nodiscard]] double disparity_px(double depth_m) const { return fx_px * baseline_m / depth_m; }
};

enum class Eye : std::uint8_t { kLeft, kRight };

// An eye's optical centre in the world frame and the robot heading it shares.
struct EyePose {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_rad = 0.0;
};

EyePose eye_pose(const StereoRig& rig, const Pose2d& robot, Eye eye);

// Direction of the ray through pixel (u, v) in the world frame, scaled so that its
// component along the optical axis is 1: the point eye + t·dir has depth Z = t.
Eigen::Vector3d pixel_ray(const StereoRig& rig, double yaw_rad, double u_px, double v_px);

// Projects a world point into an eye. Returns false (outputs untouched) if the point is not
// in front of the camera; the pixel may lie outside the image.
bool project(const StereoRig& rig, const EyePose& eye, const Eigen::Vector3d& p_world, double& u_px,
             double& v_px, double& depth_m);

}  // namespace parallax::sim
