// Top-down maps: writes the PNGs of paper6x6, paper7x10 and random:1 (plus one with
// walkers and a driven path) to <build>/maps/ for a person to look at, and checks the
// images hold what they should.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "sim_hal/world/grid_planner.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/map_image.hpp"

namespace parallax::sim {
namespace {

std::string maps_dir() {
  std::filesystem::create_directories(PARALLAX_MAPS_DIR);
  return PARALLAX_MAPS_DIR;
}

TEST(MapImage, WritesThePaperAndRandomMaps) {
  for (const char* spec :
       {"paper6x6", "paper7x10", "random:1", "random:3,size=8x8,obstacles=12,moving=3"}) {
    const LoadResult r = make_world(spec);
    ASSERT_TRUE(r.ok()) << r.error;
    std::string file = spec;
    for (char& c : file) {
      if (c == ':' || c == ',' || c == '=') c = '_';
    }
    MapImageOptions opt;
    if (std::string(spec).find("moving") != std::string::npos) {
      // A made-up driven path to show how one is drawn: the planned path, wobbled.
      const PlanResult p = plan_start_to_goal(*r.world);
      for (std::size_t i = 1; i < p.path_m.size(); ++i) {
        for (int k = 0; k < 10; ++k) {
          const double f = k / 10.0;
          const Eigen::Vector2d q = (1 - f) * p.path_m[i - 1] + f * p.path_m[i];
          opt.driven_path_m.push_back(q + Eigen::Vector2d(0.08 * std::sin(7 * q.y()), 0.0));
        }
      }
      opt.driven_path_m.push_back(p.path_m.back());
    }
    const std::string path = maps_dir() + "/" + file + ".png";
    ASSERT_EQ(write_map_png(*r.world, path, opt), "");
    const cv::Mat img = cv::imread(path);
    ASSERT_FALSE(img.empty());
    // 100 px per metre plus margins and the legend.
    EXPECT_GE(img.cols, static_cast<int>(r.world->size_x_m * 100) + 300);
    EXPECT_GE(img.rows, static_cast<int>(r.world->size_y_m * 100) + 100);
  }
}

TEST(MapImage, DrawsStartGoalAndPathInTheirColours) {
  const LoadResult r = make_world("paper6x6");
  ASSERT_TRUE(r.ok());
  const cv::Mat img = render_map(*r.world);
  auto count = [&](cv::Vec3b bgr) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        n += std::abs(p[0] - bgr[0]) < 30 && std::abs(p[1] - bgr[1]) < 30 &&
             std::abs(p[2] - bgr[2]) < 30;
      }
    }
    return n;
  };
  EXPECT_GT(count({60, 160, 40}), 100);   // start (green)
  EXPECT_GT(count({40, 40, 215}), 100);   // goal (red)
  EXPECT_GT(count({200, 110, 20}), 500);  // shortest path (blue)
  EXPECT_GT(count({20, 120, 240}), 500);  // person outlines (orange)
}

// Tracks drawn in their colour (with three legend rows) only when given; a reactive walker
// that was stepped adds the walked-path legend row.
TEST(MapImage, DrawsTracksOnlyWhenGivenAndNamesTheWalkedPaths) {
  const LoadResult r = make_world("random:9001,moving=2,walkers=reactive");
  ASSERT_TRUE(r.ok()) << r.error;
  World w = *r.world;
  MapImageOptions plain;
  plain.draw_shortest_path = false;
  MapImageOptions tracked = plain;
  for (int i = 0; i < 30; ++i) {
    tracked.tracks.samples.push_back({3, 0.1 * i, {1.0 + 0.05 * i, 3.0}, {0.5, 0.0}, 0.1, i > 2});
  }
  auto count = [](const cv::Mat& img) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        n += std::abs(p[0] - 150) < 30 && std::abs(p[1] - 20) < 30 && std::abs(p[2] - 230) < 30;
      }
    }
    return n;
  };
  const int without = count(render_map(w, plain));
  EXPECT_GT(count(render_map(w, tracked)), without + 300);
  EXPECT_EQ(map_legend_rows(w, tracked), map_legend_rows(w, plain) + 3);
  const int rows_unstepped = map_legend_rows(w, plain);
  for (Obstacle& o : w.obstacles) {
    if (o.reactive()) o.track.poses = {{1.0, 1.0, 0.0}, {1.1, 1.0, 0.0}};
  }
  EXPECT_EQ(map_legend_rows(w, plain), rows_unstepped + 1);
  ASSERT_EQ(write_map_png(w, maps_dir() + "/tracks_random_9001.png", tracked), "");
}

TEST(MapImage, BadPathIsAnError) {
  const LoadResult r = make_world("paper6x6");
  ASSERT_TRUE(r.ok());
  EXPECT_NE(write_map_png(*r.world, "/nonexistent/dir/map.png"), "");
}

}  // namespace
}  // namespace parallax::sim
