#include "sim_hal/render/stereo_rig.hpp"

#include <cmath>

namespace parallax::sim {

StereoRig StereoRig::from_config(const config::StereoCamera& c) {
  StereoRig r;
  r.width_px = c.width_px;
  r.height_px = c.height_px;
  r.fx_px = c.fx_px();
  r.fy_px = r.fx_px;
  r.cx_px = c.cx_px();
  r.cy_px = c.cy_px();
  r.baseline_m = c.baseline_m;
  r.mount_height_m = c.mount_height_m;
  r.mount_forward_m = c.mount_forward_m;
  r.mount_pitch_rad = c.mount_pitch_rad;
  return r;
}

EyePose eye_pose(const StereoRig& rig, const Pose2d& robot, Eye eye) {
  const double c = std::cos(robot.yaw_rad);
  const double s = std::sin(robot.yaw_rad);
  // Body frame: x forward, y left. The right eye is at −baseline along body y.
  const double fwd = rig.mount_forward_m;
  const double left = eye == Eye::kLeft ? 0.0 : -rig.baseline_m;
  return {robot.x_m + c * fwd - s * left, robot.y_m + s * fwd + c * left, rig.mount_height_m,
          robot.yaw_rad};
}

Eigen::Vector3d pixel_ray(const StereoRig& rig, double yaw_rad, double u_px, double v_px) {
  const double a = (u_px - rig.cx_px) / rig.fx_px;  // camera x (right) per unit depth
  const double b = (v_px - rig.cy_px) / rig.fy_px;  // camera y (down) per unit depth
  const double cp = std::cos(rig.mount_pitch_rad);
  const double sp = std::sin(rig.mount_pitch_rad);
  // Body frame: optical axis (cp, 0, −sp), image down (−sp, 0, −cp), image right (0, −1, 0).
  const double fwd = cp - b * sp;
  const double left = -a;
  const double up = -sp - b * cp;
  const double cy = std::cos(yaw_rad);
  const double sy = std::sin(yaw_rad);
  return {cy * fwd - sy * left, sy * fwd + cy * left, up};
}

bool project(const StereoRig& rig, const EyePose& eye, const Eigen::Vector3d& p_world, double& u_px,
             double& v_px, double& depth_m) {
  const double rx = p_world.x() - eye.x_m;
  const double ry = p_world.y() - eye.y_m;
  const double up = p_world.z() - eye.z_m;
  const double cy = std::cos(eye.yaw_rad);
  const double sy = std::sin(eye.yaw_rad);
  const double fwd = cy * rx + sy * ry;
  const double left = -sy * rx + cy * ry;
  const double cp = std::cos(rig.mount_pitch_rad);
  const double sp = std::sin(rig.mount_pitch_rad);
  const double z = cp * fwd - sp * up;
  if (!(z > 1e-9)) return false;
  const double x = -left;
  const double y = -sp * fwd - cp * up;
  u_px = rig.cx_px + rig.fx_px * x / z;
  v_px = rig.cy_px + rig.fy_px * y / z;
  depth_m = z;
  return true;
}

}  // namespace parallax::sim
