// Instance ids, boxes, counts and visible fractions against the images they describe, and
// against renders of each obstacle alone; persons come out as persons.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim {
namespace {

RenderTarget render(const World& w, const Pose2d& pose, double pitch, double t_s = 0.0) {
  StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  rig.mount_pitch_rad = pitch;
  RenderOptions opt;
  opt.noise_sigma_grey = 0.0;
  StereoRenderer r(rig, opt);
  RenderTarget t;
  r.render(w, pose, t_s, 0, t);
  return t;
}

struct Measured {
  int count = 0;
  PixelBox box{1 << 30, 1 << 30, -1, -1};
  float nearest = kNoHitDepth;
};

std::map<int, Measured> measure(const RenderTarget& t) {
  std::map<int, Measured> m;
  for (int v = 0; v < t.height_px; ++v) {
    for (int u = 0; u < t.width_px; ++u) {
      const int id = t.instance[t.index(u, v)];
      if (id == 0) continue;
      Measured& x = m[id];
      ++x.count;
      x.box.x_min = std::min(x.box.x_min, u);
      x.box.y_min = std::min(x.box.y_min, v);
      x.box.x_max = std::max(x.box.x_max, u);
      x.box.y_max = std::max(x.box.y_max, v);
      x.nearest = std::min(x.nearest, t.depth_m[t.index(u, v)]);
    }
  }
  return m;
}

const std::vector<Pose2d> kPoses = {
    {0.5, 0.5, 0.785}, {5.5, 5.5, -2.4}, {3.0, 0.4, 1.6}, {0.4, 3.0, -0.3}, {2.8, 2.2, 0.9}};

class InstanceTruth : public ::testing::TestWithParam<double> {};

TEST_P(InstanceTruth, BoxesAreTightAndCountsMatchTheInstanceImage) {
  const World w = test::busy_room();
  for (const Pose2d& pose : kPoses) {
    const RenderTarget t = render(w, pose, GetParam());
    const std::map<int, Measured> m = measure(t);
    ASSERT_EQ(m.size(), t.obstacles.size()) << "every obstacle seen is listed, and only those";
    for (const ObstacleTruth& o : t.obstacles) {
      ASSERT_TRUE(m.count(o.id)) << o.id;
      const Measured& x = m.at(o.id);
      EXPECT_EQ(o.visible_px, x.count) << o.id;
      EXPECT_EQ(o.box.x_min, x.box.x_min) << o.id;
      EXPECT_EQ(o.box.y_min, x.box.y_min) << o.id;
      EXPECT_EQ(o.box.x_max, x.box.x_max) << o.id;
      EXPECT_EQ(o.box.y_max, x.box.y_max) << o.id;
      EXPECT_FLOAT_EQ(o.nearest_depth_m, x.nearest) << o.id;
      EXPECT_GE(o.unoccluded_px, o.visible_px) << o.id;
      EXPECT_GT(o.visible_fraction, 0.0);
      EXPECT_LE(o.visible_fraction, 1.0);
      const auto it = std::find_if(w.obstacles.begin(), w.obstacles.end(),
                                   [&](const Obstacle& ob) { return ob.id == o.id; });
      ASSERT_NE(it, w.obstacles.end());
      EXPECT_EQ(o.kind, it->kind);
      EXPECT_EQ(o.touches_border, o.box.x_min == 0 || o.box.y_min == 0 ||
                                      o.box.x_max == t.width_px - 1 ||
                                      o.box.y_max == t.height_px - 1);
    }
  }
}

TEST_P(InstanceTruth, UnoccludedCountIsWhatTheObstacleCoversAlone) {
  const World w = test::busy_room();
  for (const Pose2d& pose : kPoses) {
    const RenderTarget all = render(w, pose, GetParam());
    for (const Obstacle& o : w.obstacles) {
      World alone = w;
      alone.obstacles = {o};
      const RenderTarget one = render(alone, pose, GetParam());
      const ObstacleTruth* in_all = all.find(o.id);
      const ObstacleTruth* by_itself = one.find(o.id);
      if (by_itself == nullptr) {
        EXPECT_EQ(in_all, nullptr) << "not in view at all";
        continue;
      }
      EXPECT_EQ(by_itself->visible_fraction, 1.0) << o.id;
      if (in_all != nullptr) {
        EXPECT_EQ(in_all->unoccluded_px, by_itself->visible_px) << o.id;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Pitches, InstanceTruth, ::testing::Values(0.0, 0.2));

TEST(InstanceTruth, HalfHiddenBoxIsHalfVisible) {
  // A 0.4 m wide box 4 m ahead, dead centre; a tall wall-like box 2 m ahead whose edge is
  // on the line of sight through the far box's centre hides its right half.
  World w = test::empty_room(10.0, 8.0, 2.0);
  const Pose2d pose{0.9, 4.0, 0.0};                                     // eye at (1.0, 4.0)
  w.obstacles.push_back(test::crate(1, 5.2, 4.0, 0.0, 0.2, 0.2, 1.0));  // face at x = 5
  w.obstacles.push_back(test::crate(2, 3.1, 3.5, 0.0, 0.1, 0.5, 1.5));  // y 3.0 .. 4.0
  const RenderTarget t = render(w, pose, 0.0);
  const ObstacleTruth* far = t.find(1);
  const ObstacleTruth* near = t.find(2);
  ASSERT_NE(far, nullptr);
  ASSERT_NE(near, nullptr);
  EXPECT_NEAR(far->visible_fraction, 0.5, 0.03);
  EXPECT_EQ(near->visible_fraction, 1.0);
  // The visible half is the left one: its box ends at the image centre.
  EXPECT_NEAR(far->box.x_max, 159.5, 1.0);
}

TEST(InstanceTruth, PersonHasTwoLegsATorsoArmsAndAHead) {
  World w = test::empty_room(8.0, 6.0, 1.0);
  w.obstacles.push_back(test::person(4, 4.6, 3.0, 3.14159, {180, 40, 40}, {40, 50, 90}));
  const Pose2d pose{0.5, 3.0, 0.0};
  const RenderTarget t = render(w, pose, 0.0);
  const StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  const EyePose eye = eye_pose(rig, pose, Eye::kLeft);
  // Row of height z on the person's front (x = 4.6 − depth_m, facing the camera).
  auto row_at = [&](double z, double depth_m = 0.0) {
    double u = 0, v = 0, d = 0;
    EXPECT_TRUE(project(rig, eye, {4.6 - depth_m, 3.0, z}, u, v, d));
    return static_cast<int>(std::lround(v));
  };
  auto runs = [&](int v, int& total) {
    int n = 0;
    total = 0;
    bool in = false;
    for (int u = 0; u < t.width_px; ++u) {
      const bool p = t.instance[t.index(u, v)] == 4;
      total += p ? 1 : 0;
      if (p && !in) ++n;
      in = p;
    }
    return n;
  };
  int legs_px = 0;
  int torso_px = 0;
  int head_px = 0;
  EXPECT_EQ(runs(row_at(0.45), legs_px), 2) << "two legs with floor between them";
  runs(row_at(1.2), torso_px);
  EXPECT_EQ(runs(row_at(1.62), head_px), 1);
  EXPECT_GT(torso_px, 2 * head_px) << "shoulders and arms are wider than the head";
  EXPECT_GT(head_px, 5);
  const ObstacleTruth* p = t.find(4);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->kind, ObstacleKind::kPerson);
  EXPECT_NEAR(p->box.y_min, row_at(1.78, 0.115), 1.0) << "top of the hair, at its front";
  EXPECT_NEAR(p->box.y_max, row_at(0.0, 0.065), 1.0) << "feet, at the front of the legs";
}

TEST(InstanceTruth, MovingPersonIsRenderedWhereItIsAtThatTime) {
  World w = test::empty_room(8.0, 6.0, 1.0);
  Obstacle walker = test::person(9, 4.0, 1.5, 0.0, {60, 60, 200}, {40, 40, 40});
  walker.waypoints_m = {{4.0, 1.5}, {4.0, 4.5}};
  walker.speed_m_s = 1.0;
  w.obstacles.push_back(walker);
  const Pose2d pose{0.5, 3.0, 0.0};
  const RenderTarget at0 = render(w, pose, 0.0, 0.0);
  const RenderTarget at3 = render(w, pose, 0.0, 3.0);
  ASSERT_NE(at0.find(9), nullptr);
  ASSERT_NE(at3.find(9), nullptr);
  // Walking north (+y) is walking to the camera's left.
  EXPECT_LT(at3.find(9)->box.x_max, at0.find(9)->box.x_min);
}

}  // namespace
}  // namespace parallax::sim
