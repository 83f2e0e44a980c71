#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "tools/dataset/dataset_writer.hpp"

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

}  // namespace
}  // namespace parallax::tools
