// Ground-truth depth against ray intersections worked out here, independently of the
// renderer's own ray code: the camera rotation is built from Eigen rotations, the
// intersections are solved in 3D.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim {
namespace {

// Camera-to-world rotation: camera (x right, y down, z forward) → body (x fwd, y left,
// z up), pitched down about body y, turned by yaw about z.
Eigen::Matrix3d camera_to_world(double yaw, double pitch) {
  Eigen::Matrix3d cam_to_body;
  cam_to_body << 0, 0, 1,  //
      -1, 0, 0,            //
      0, -1, 0;
  // Pitching down is a positive rotation about body y (x forward tips towards −z).
  const Eigen::Matrix3d pitch_down = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).matrix();
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix() * pitch_down * cam_to_body;
}

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d dir;  // camera-frame (x, y, 1) rotated: depth = parameter
};

Ray ray_through(const StereoRig& rig, const Pose2d& robot, int u, int v) {
  const double c = std::cos(robot.yaw_rad);
  const double s = std::sin(robot.yaw_rad);
  Ray r;
  r.origin = {robot.x_m + c * rig.mount_forward_m, robot.y_m + s * rig.mount_forward_m,
              rig.mount_height_m};
  const Eigen::Vector3d cam((u - rig.cx_px) / rig.fx_px, (v - rig.cy_px) / rig.fy_px, 1.0);
  r.dir = camera_to_world(robot.yaw_rad, rig.mount_pitch_rad) * cam;
  return r;
}

// Depth of the first hit with a vertical cylinder's side, if any.
std::optional<double> hit_cylinder_side(const Ray& r, Eigen::Vector2d centre, double radius,
                                        double z0, double z1) {
  const Eigen::Vector2d o = r.origin.head<2>() - centre;
  const Eigen::Vector2d d = r.dir.head<2>();
  const double a = d.squaredNorm();
  const double b = 2.0 * o.dot(d);
  const double c = o.squaredNorm() - radius * radius;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return std::nullopt;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  const double z = r.origin.z() + t * r.dir.z();
  if (t <= 0 || z < z0 || z > z1) return std::nullopt;
  return t;
}

std::optional<double> hit_floor(const Ray& r) {
  if (r.dir.z() >= 0) return std::nullopt;
  return -r.origin.z() / r.dir.z();
}

RenderTarget render(const World& w, const Pose2d& pose, double pitch) {
  StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  rig.mount_pitch_rad = pitch;
  RenderOptions opt;
  opt.noise_sigma_grey = 0.0;
  StereoRenderer r(rig, opt);
  RenderTarget t;
  r.render(w, pose, 0.0, 0, t);
  return t;
}

class DepthTruth : public ::testing::TestWithParam<double> {};

TEST_P(DepthTruth, PillarInFrontMatchesRayCylinderIntersection) {
  const double pitch = GetParam();
  World w = test::empty_room(10.0, 10.0, 2.0);
  w.obstacles.push_back(test::pillar(7, 4.0, 5.3, 0.3, 2.0));
  const Pose2d pose{1.0, 5.0, 0.05};
  const RenderTarget t = render(w, pose, pitch);
  const StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  StereoRig pr = rig;
  pr.mount_pitch_rad = pitch;
  int checked = 0;
  int label_mismatch = 0;
  for (int v = 0; v < t.height_px; ++v) {
    for (int u = 0; u < t.width_px; ++u) {
      const auto hit = hit_cylinder_side(ray_through(pr, pose, u, v), {4.0, 5.3}, 0.3, 0.0, 2.0);
      const bool labelled = t.instance[t.index(u, v)] == 7;
      if (hit.has_value() != labelled) ++label_mismatch;
      if (!hit || !labelled) continue;
      EXPECT_NEAR(t.depth_m[t.index(u, v)], *hit, 2e-6 * *hit) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
  EXPECT_EQ(label_mismatch, 0);
}

TEST_P(DepthTruth, FloorMatchesRayPlaneIntersection) {
  const double pitch = GetParam();
  const World w = test::empty_room(10.0, 10.0, 1.0);
  const Pose2d pose{5.0, 5.0, 2.0};
  const RenderTarget t = render(w, pose, pitch);
  StereoRig pr = StereoRig::from_config(config::StereoCamera{});
  pr.mount_pitch_rad = pitch;
  int checked = 0;
  for (int v = 0; v < t.height_px; ++v) {
    for (int u = 0; u < t.width_px; u += 7) {
      const Ray r = ray_through(pr, pose, u, v);
      const auto z = hit_floor(r);
      if (!z) continue;
      const Eigen::Vector3d p = r.origin + *z * r.dir;
      // Floor points well inside the room (the walls are ≥ 4.5 m away from them).
      if (p.head<2>().cwiseAbs().maxCoeff() > 9.0 || p.head<2>().minCoeff() < 1.0 || *z > 4.0) {
        continue;
      }
      EXPECT_NEAR(t.depth_m[t.index(u, v)], *z, 2e-6 * *z) << u << "," << v;
      EXPECT_EQ(t.instance[t.index(u, v)], 0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

INSTANTIATE_TEST_SUITE_P(Pitches, DepthTruth, ::testing::Values(0.0, 0.25, -0.15));

TEST(DepthTruth, FloorRowsAtPitchZeroHaveDepthHfOverRowOffset) {
  const World w = test::empty_room(12.0, 12.0, 1.0);
  const RenderTarget t = render(w, {6.0, 6.0, 0.0}, 0.0);
  const StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  for (int v = 140; v < t.height_px; ++v) {
    const double expected = rig.mount_height_m * rig.fy_px / (v - rig.cy_px);
    for (int u = 0; u < t.width_px; ++u) {
      ASSERT_NEAR(t.depth_m[t.index(u, v)], expected, 1e-6 * expected) << u << "," << v;
    }
  }
}

TEST(DepthTruth, FacingWallHasConstantDepth) {
  // Facing +x from x = 2 (eye at 2.1) in a 6 m room: the far wall at x = 6 fills the
  // view between floor and wall top, a fronto-parallel plane at Z = 3.9.
  const World w = test::empty_room(6.0, 6.0, 1.0);
  const RenderTarget t = render(w, {2.0, 3.0, 0.0}, 0.0);
  const StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  const double z = 3.9;
  const int v_top = static_cast<int>(std::ceil(rig.cy_px - rig.fy_px * (1.0 - 0.25) / z));
  const int v_foot = static_cast<int>(std::floor(rig.cy_px + rig.fy_px * 0.25 / z));
  ASSERT_LT(v_top + 2, v_foot - 2);
  for (int v = 0; v < t.height_px; ++v) {
    for (int u = 0; u < t.width_px; ++u) {
      const float d = t.depth_m[t.index(u, v)];
      if (v >= v_top && v <= v_foot) {
        ASSERT_NEAR(d, z, 1e-6) << u << "," << v;
      } else if (v < v_top) {
        ASSERT_EQ(d, kNoHitDepth) << "sky above the wall " << u << "," << v;
      } else {
        ASSERT_LT(d, z) << "floor in front of the wall " << u << "," << v;
      }
    }
  }
}

TEST(DepthTruth, BoxTopSeenFromAboveHasFloorLikeDepth) {
  // A low box (0.15 m, below the camera): its top face is seen, at the depth of the plane
  // z = 0.15 along each ray.
  World w = test::empty_room(8.0, 8.0, 1.0);
  w.obstacles.push_back(test::crate(3, 2.0, 4.0, 0.0, 0.4, 0.6, 0.15));
  const Pose2d pose{0.5, 4.0, 0.0};
  const RenderTarget t = render(w, pose, 0.0);
  const StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  int tops = 0;
  for (int v = 0; v < t.height_px; ++v) {
    for (int u = 0; u < t.width_px; ++u) {
      if (t.instance[t.index(u, v)] != 3) continue;
      const Ray r = ray_through(rig, pose, u, v);
      const double t_front = (1.6 - r.origin.x()) / r.dir.x();
      const double z_front = r.origin.z() + t_front * r.dir.z();
      const double t_top = (0.15 - r.origin.z()) / r.dir.z();
      if (z_front >= 0.0 && z_front <= 0.15) {
        EXPECT_NEAR(t.depth_m[t.index(u, v)], t_front, 2e-6 * t_front) << u << "," << v;
      } else {
        EXPECT_NEAR(t.depth_m[t.index(u, v)], t_top, 2e-6 * t_top) << u << "," << v;
        ++tops;
      }
    }
  }
  EXPECT_GT(tops, 300);
}

}  // namespace
}  // namespace parallax::sim
