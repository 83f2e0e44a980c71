#include "firmware/control/sector_memory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace parallax::control {
namespace {

constexpr double kPi = std::numbers::pi;

SectorDistances free_frame() {
  SectorDistances d;
  d.nearest_m.fill(5.0);
  return d;
}

TEST(SectorMemory, FrameInFrontShowsInTheCentreVirtualSectorsAsCentreRange) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[2] = 2.0;  // centre camera sector, depth 2 m from the eye
  const Pose2 p{1.0, 1.0, 0.0};
  m.update(cam, p, 0.0);
  EXPECT_EQ(m.size(), 3U);
  const auto v = m.sectors(p).nearest_m;
  // Eye 0.1 m ahead: the centre point lies 2.1 m ahead of the robot centre.
  EXPECT_NEAR(v[2], 2.1, 1e-4);  // the middle point sits 0.5 px off the optical axis
  EXPECT_DOUBLE_EQ(v[0], 5.0);
  EXPECT_DOUBLE_EQ(v[4], 5.0);
}

TEST(SectorMemory, ObstacleThatLeftTheFovIsRememberedInTheSideSector) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[0] = 1.0;  // left edge of the image, 1 m
  m.update(cam, {0, 0, 0}, 0.0);
  // Turn right by 60°: the obstacle is now at about +85° bearing, outside the camera.
  const Pose2 turned{0, 0, -60.0 * kPi / 180.0};
  m.update(free_frame(), turned, 0.5);
  EXPECT_GT(m.size(), 0U);
  const auto v = m.sectors(turned).nearest_m;
  EXPECT_LT(v[0], 1.3);  // left virtual sector (25°..100°)
  EXPECT_DOUBLE_EQ(v[2], 5.0);
  EXPECT_DOUBLE_EQ(v[4], 5.0);
}

// The body depth: a face seen 1 m ahead also fills the ray 0.2 m behind it, so when the
// robot has driven up beside the obstacle, the body (never seen) is nearer than the face.
TEST(SectorMemory, BodyDepthAddsThePointsBehindEachFace) {
  SectorMemoryConfig c;
  c.body_depth_m = 0.2;
  SectorMemory with_body(c);
  SectorMemory face_only;
  SectorDistances cam = free_frame();
  cam.nearest_m[2] = 1.0;
  for (SectorMemory* m : {&with_body, &face_only})
    m->update(cam, {0, 0, 0}, 0.0);
  EXPECT_EQ(face_only.size(), 3U);
  ASSERT_EQ(with_body.size(), 6U);
  double far_x = 0.0;
  for (std::size_t i = 0; i < with_body.size(); ++i)
    far_x = std::max(far_x, with_body.point(i).x_m);
  EXPECT_NEAR(far_x, 0.1 + 1.2, 1e-9);  // eye 0.1 m ahead of the centre, face + body
  // Beside the obstacle: the robot 0.3 m to its right and level with the back of it.
  const Pose2 beside{1.25, -0.3, 0.0};
  const double near_body = with_body.sectors(beside).nearest_m[0];
  const double near_face = face_only.sectors(beside).nearest_m[0];
  // The rightmost rays of the centre sector pass 0.09 m (face) / 0.11 m (body) right of the
  // axis: the face points are ≥ 0.25 m from this pose, a body point is 0.19 m from it
  // (inside a 0.20 m footprint: the shield would call it contact).
  EXPECT_GT(near_face, 0.25);
  EXPECT_LT(near_body, 0.20);
}

TEST(SectorMemory, CurrentFrameReplacesPointsInsideTheFov) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[2] = 1.0;
  m.update(cam, {0, 0, 0}, 0.0);
  m.update(free_frame(), {0, 0, 0}, 0.1);  // the obstacle is gone (or was a false reading)
  EXPECT_EQ(m.size(), 0U);
  EXPECT_DOUBLE_EQ(m.sectors({0, 0, 0}).nearest_m[2], 5.0);
}

// Stereo's half-occlusion: a point at depth Z in the left image's columns u < fx·T/Z has
// no match in the right image, so a frame that reads "free" there has not looked at it.
TEST(SectorMemory, WithABaselineAFrameKeepsWhatOnlyTheLeftEyeSees) {
  SectorMemoryConfig stereo;
  stereo.stereo_baseline_m = 0.12;
  SectorMemory left_eye;  // baseline 0: the left eye's whole field is cleared
  SectorMemory both(stereo);
  SectorDistances cam = free_frame();
  cam.nearest_m[1] = 0.30;  // second sector from the left (bearings 10–20°), 0.3 m from the eye
  for (SectorMemory* m : {&left_eye, &both})
    m->update(cam, {0, 0, 0}, 0.0);
  // Turn right by 8°: those points move to about columns 35–85 px from the left border,
  // inside the strip u < fx·T/Z ≈ 91 px that the right eye does not see.
  const Pose2 turned{0, 0, -8.0 * kPi / 180.0};
  for (SectorMemory* m : {&left_eye, &both})
    m->update(free_frame(), turned, 0.1);
  EXPECT_EQ(left_eye.size(), 0U);
  EXPECT_EQ(both.size(), 3U);
  EXPECT_LT(both.sectors(turned).nearest_m[1], 0.6);
  // Turned left by 15°, both eyes see them (columns ≥ 135 px): the frame replaces them.
  both.update(free_frame(), {0, 0, 15.0 * kPi / 180.0}, 0.2);
  EXPECT_EQ(both.size(), 0U);
}

TEST(SectorMemory, PointsExpireAfterTheHorizon) {
  SectorMemoryConfig c;
  c.horizon_s = 1.0;
  SectorMemory m(c);
  SectorDistances cam = free_frame();
  cam.nearest_m[4] = 1.0;
  m.update(cam, {0, 0, 0}, 0.0);
  const Pose2 turned{0, 0, kPi / 2};  // turned left: the points are behind-right, off camera
  m.update(free_frame(), turned, 0.9);
  EXPECT_EQ(m.size(), 3U);
  m.update(free_frame(), turned, 1.01);
  EXPECT_EQ(m.size(), 0U);
}

TEST(SectorMemory, NearPointsOutliveTheHorizonWhenKeepWithinIsSet) {
  SectorMemoryConfig c;
  c.horizon_s = 1.0;
  c.keep_within_m = 0.6;
  SectorMemory m(c);
  SectorDistances cam = free_frame();
  cam.nearest_m[4] = 0.3;  // right edge, about 0.45 m from the centre
  cam.nearest_m[0] = 1.5;  // left edge, about 1.7 m from the centre
  m.update(cam, {0, 0, 0}, 0.0);
  ASSERT_EQ(m.size(), 6U);
  const Pose2 turned{0, 0, kPi};  // both sets now behind the camera
  m.update(free_frame(), turned, 5.0);
  EXPECT_EQ(m.size(), 3U);        // the far left points expired, the near right ones are kept
  const Pose2 away{2.0, 0, kPi};  // driven 2 m away: no longer near, and old
  m.update(free_frame(), away, 5.1);
  EXPECT_EQ(m.size(), 0U);
}

TEST(SectorMemory, PointsMoveWithTheRobotInTheOdometryFrame) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[2] = 1.0;  // point ≈ (1.1, 0)
  m.update(cam, {0, 0, 0}, 0.0);
  // Drive to (1.1, -0.6) facing +x: the point is at +90° on the left, 0.6 m away.
  const Pose2 p{1.1, -0.6, 0.0};
  m.update(free_frame(), p, 0.2);
  const auto v = m.sectors(p).nearest_m;
  EXPECT_NEAR(v[0], 0.505, 0.01);  // nearest of the three points (lateral ±0.095 m)
  EXPECT_DOUBLE_EQ(v[2], 5.0);
}

TEST(SectorMemory, FarPointsAndNonFiniteReadingsAreIgnored) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[1] = NAN;
  cam.nearest_m[3] = -1.0;
  cam.nearest_m[0] = 4.0;
  m.update(cam, {0, 0, 0}, 0.0);
  EXPECT_EQ(m.size(), 3U);
  m.update(free_frame(), {-3.0, 0, kPi}, 0.1);  // 7 m away now: beyond max range
  EXPECT_EQ(m.size(), 0U);
}

TEST(SectorMemory, CapacityIsFixedOldestEvicted) {
  SectorMemoryConfig c;
  c.horizon_s = 1e9;
  c.points_per_sector = 8;
  c.max_range_m = 1000.0;
  SectorMemory m(c);
  SectorDistances cam;
  cam.nearest_m.fill(1.0);
  // Jump 2 m sideways (−y) per frame facing +x: every frame's 40 points leave the FOV at
  // once and accumulate: 100 frames overflow the capacity.
  for (int i = 0; i < 100; ++i)
    m.update(cam, {0, -2.0 * i, 0}, 0.1 * i);
  EXPECT_EQ(m.size(), kMemoryCapacity);
  EXPECT_EQ(m.evicted(), 100U * 40U - kMemoryCapacity);
  // The newest survive: the previous frame's points at about 60° left, 1.7–2.5 m.
  const auto v = m.sectors({0, -198.0, 0}).nearest_m;
  EXPECT_LT(v[0], 2.6);
  EXPECT_LT(v[2], 1.2);  // the current frame
}

TEST(SectorMemory, BehindTheWideFieldIsNotInAnySector) {
  SectorMemory m;
  SectorDistances cam = free_frame();
  cam.nearest_m[2] = 1.0;
  m.update(cam, {0, 0, 0}, 0.0);
  const Pose2 back{0, 0, kPi};  // the points are now straight behind
  m.update(free_frame(), back, 0.1);
  EXPECT_EQ(m.size(), 3U);
  for (double d : m.sectors(back).nearest_m)
    EXPECT_DOUBLE_EQ(d, 5.0);
}

}  // namespace
}  // namespace parallax::control
