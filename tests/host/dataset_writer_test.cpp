#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "tools/dataset/dataset_writer.hpp"
#include "tools/dataset/scene_sampler.hpp"

namespace parallax::tools {
namespace {

sim::RenderTarget frame_with(std::vector<sim::ObstacleTruth> obstacles) {
  sim::RenderTarget f;
  f.resize(320, 240);
  f.obstacles = std::move(obstacles);
  return f;
}

sim::ObstacleTruth truth(sim::ObstacleKind k, int x0, int y0, int x1, int y1, double visible) {
  sim::ObstacleTruth t;
  t.kind = k;
  t.box = {x0, y0, x1, y1};
  t.visible_fraction = visible;
  return t;
}

TEST(DatasetWriter, YoloLabelsAreNormalisedPixelEdgeBoxes) {
  const auto f = frame_with({truth(sim::ObstacleKind::kPillar, 0, 0, 319, 239, 1.0),
                             truth(sim::ObstacleKind::kPerson, 100, 50, 131, 149, 0.8)});
  EXPECT_EQ(yolo_labels(f, {}),
            "2 0.500000 0.500000 1.000000 1.000000\n"
            "0 0.362500 0.416667 0.100000 0.416667\n");
}

TEST(DatasetWriter, HiddenAndTinyObjectsAreLeftOut) {
  const auto f = frame_with({truth(sim::ObstacleKind::kBox, 10, 10, 50, 50, 0.1),
                             truth(sim::ObstacleKind::kBox, 10, 10, 11, 50, 1.0)});
  EXPECT_EQ(yolo_labels(f, {}), "");
}

TEST(DatasetWriter, WritesTheUltralyticsLayout) {
  const std::string dir = ::testing::TempDir() + "/ds-" + std::to_string(getpid());
  ASSERT_EQ(write_data_yaml(dir), "");
  const auto f = frame_with({truth(sim::ObstacleKind::kBox, 10, 10, 50, 50, 1.0)});
  ASSERT_EQ(write_sample(dir, "val", "000001", f, {}), "");
  EXPECT_TRUE(std::filesystem::exists(dir + "/images/val/000001.png"));
  std::ifstream labels(dir + "/labels/val/000001.txt");
  std::string line;
  ASSERT_TRUE(std::getline(labels, line));
  EXPECT_EQ(line.substr(0, 2), "1 ");
  std::ifstream yaml(dir + "/data.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("2: pillar"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The frames of the random mix are what the shipped detector's evaluation seeds were
// measured on: the first world and pose of seed 2718's test split stay where they were.
TEST(SceneSampler, RandomMixDrawsTheWorldsItAlwaysDrew) {
  SceneSampler a(2718, 2, 8);
  sim::World w;
  sim::Pose2d p;
  double t_s = 0.0;
  std::string err;
  ASSERT_TRUE(a.next(0, w, p, t_s, err)) << err;
  EXPECT_EQ(w.name, "random:2718200000,size=6x4,obstacles=13,moving=0");
  EXPECT_NEAR(p.x_m, 4.839898295612, 1e-9);
  EXPECT_NEAR(p.y_m, 2.805570487009, 1e-9);
  EXPECT_NEAR(p.yaw_rad, -2.692860438219, 1e-9);
  EXPECT_NEAR(t_s, 2.206519318883, 1e-9);
}

// Tracking scenes: world k is a random world with two or more walkers (k % 3 == 0), a
// clutter course of posts with walkers (1) or a crowd (2); the same seed gives the same
// frames.
TEST(SceneSampler, TrackingMixHasWalkersClutterAndCrowds) {
  SceneSampler a(5, 0, 2, SceneMix::kTracking);
  SceneSampler b(5, 0, 2, SceneMix::kTracking);
  sim::World wa, wb;
  for (int k = 0; k < 12; ++k) {
    sim::Pose2d pa, pb;
    double ta = 0.0, tb = 0.0;
    std::string err;
    ASSERT_TRUE(a.next(k, wa, pa, ta, err)) << err;
    ASSERT_TRUE(b.next(k, wb, pb, tb, err)) << err;
    EXPECT_EQ(wa.name, wb.name);
    EXPECT_EQ(pa.x_m, pb.x_m);
    EXPECT_EQ(pa.yaw_rad, pb.yaw_rad);
    EXPECT_EQ(ta, tb);
    EXPECT_GE(sim::clearance_at(wa, {pa.x_m, pa.y_m}, ta).distance_m, 0.05);
    if (k % 2 != 0) continue;
    int walkers = 0, pillars = 0;
    for (const auto& o : wa.obstacles) {
      walkers += o.moving() ? 1 : 0;
      pillars += o.kind == sim::ObstacleKind::kPillar ? 1 : 0;
    }
    switch ((k / 2) % 3) {
      case 0:
        EXPECT_EQ(wa.name.rfind("random:", 0), 0U) << wa.name;
        EXPECT_GE(walkers, 2) << wa.name;
        break;
      case 1:
        EXPECT_EQ(wa.name.rfind("clutter:", 0), 0U) << wa.name;
        EXPECT_GE(walkers, 1) << wa.name;
        EXPECT_GE(pillars, 5) << wa.name;
        break;
      default:
        EXPECT_EQ(wa.name.rfind("crowd:", 0), 0U) << wa.name;
        EXPECT_GE(walkers, 3) << wa.name;
    }
  }
}

// The mixed mix alternates: even worlds from the random mix's generator, odd ones tracking.
TEST(SceneSampler, MixedMixAlternatesWorldByWorld) {
  SceneSampler m(9, 1, 1, SceneMix::kMixed);
  sim::World w;
  for (int k = 0; k < 6; ++k) {
    sim::Pose2d p;
    double t_s = 0.0;
    std::string err;
    ASSERT_TRUE(m.next(k, w, p, t_s, err)) << err;
    const char* expected[6] = {"random:", "random:", "random:", "clutter:", "random:", "crowd:"};
    EXPECT_EQ(w.name.rfind(expected[k], 0), 0U) << k << " " << w.name;
  }
  SceneMix mix = SceneMix::kRandom;
  EXPECT_TRUE(parse_scene_mix("mixed", mix));
  EXPECT_EQ(mix, SceneMix::kMixed);
  EXPECT_FALSE(parse_scene_mix("crowds", mix));
  EXPECT_EQ(mix, SceneMix::kMixed);
}

}  // namespace
}  // namespace parallax::tools
