// The firmware's grid files read back by the mission tool (written by firmware/mapping's
// writer, read by tools/hil's reader: every cell and the placement survive), and the
// pictures drawn from them: map.png with and without a grid, the subgoal marks, and the
// subgoal's heading on a camera frame.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "firmware/config/robot_params.hpp"
#include "firmware/mapping/grid_snapshot.hpp"
#include "firmware/mapping/occupancy_grid.hpp"
#include "sim_hal/world/map_image.hpp"
#include "tools/hil/grid_file.hpp"
#include "tools/hil/hil_plots.hpp"

namespace {

namespace fs = std::filesystem;
namespace mapping = parallax::mapping;
using parallax::hil::FirmwareGrid;
using parallax::hil::GridCell;
using parallax::hil::TelemetryRecord;

fs::path temp_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A grid that has seen a wall 1.5 m ahead of `pose` for five frames.
std::unique_ptr<mapping::OccupancyGrid> grid_with_wall(const mapping::GridPose& pose) {
  auto g = std::make_unique<mapping::OccupancyGrid>(
      mapping::grid_config_for(parallax::config::kDefaultRobot));
  for (int i = 0; i < 5; ++i) {
    g->begin_frame();
    mapping::CameraReadings r;
    for (int u = 0; u < parallax::config::kDefaultRobot.camera.width_px; u += 2)
      r.add_band(static_cast<float>(u), static_cast<float>(u + 1), 1.5F);
    g->add_readings(r);
    g->integrate(pose, 0.1 * i);
  }
  return g;
}

TEST(GridFile, WrittenByTheFirmwareReadBackCellForCell) {
  const mapping::GridPose pose{2.0, 1.5, 0.8};
  auto g = grid_with_wall(pose);
  auto s = std::make_unique<mapping::GridSnapshot>();
  ASSERT_TRUE(mapping::take_grid_snapshot(*g, 12.4, pose, *s));
  const fs::path dir = temp_dir("parallax_hil_grid_file_test");
  ASSERT_TRUE(mapping::write_grid_files(dir.c_str(), "grid_t012", *s, 0.4, "snapshot"));
  ASSERT_TRUE(mapping::write_grid_files(dir.c_str(), "grid_end", *s, 0.4, "end"));
  ASSERT_TRUE(mapping::take_grid_snapshot(*g, 3.4, pose, *s));
  ASSERT_TRUE(mapping::write_grid_files(dir.c_str(), "grid_t003", *s, 0.4, "snapshot"));

  std::string err;
  const auto r = parallax::hil::read_grid_file((dir / "grid_t012.json").string(), err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->stem, "grid_t012");
  EXPECT_EQ(r->kind, "snapshot");
  EXPECT_EQ(r->frame, "odometry");
  EXPECT_DOUBLE_EQ(r->t_s, 12.4);
  EXPECT_DOUBLE_EQ(r->mission_t_s, 12.0);
  EXPECT_DOUBLE_EQ(r->resolution_m, g->config().resolution_m);
  EXPECT_NEAR(r->origin_x_m, g->min_x_m(), 1e-6);
  EXPECT_NEAR(r->origin_y_m, g->min_y_m(), 1e-6);
  EXPECT_EQ(r->width, mapping::kGridSideCells);
  EXPECT_EQ(r->height, mapping::kGridSideCells);
  EXPECT_EQ(r->occupied_units, g->occupied_units());
  EXPECT_NEAR(r->pose[0], 2.0, 1e-4);
  EXPECT_NEAR(r->pose[2], 0.8, 1e-4);
  int differ = 0, occupied = 0, free_cells = 0;
  for (int ly = 0; ly < r->height; ++ly) {
    for (int lx = 0; lx < r->width; ++lx) {
      const int units = r->units[static_cast<std::size_t>(ly * r->width + lx)];
      differ += units != g->cell_units(lx, ly) ? 1 : 0;
      occupied += r->cell(lx, ly) == GridCell::kOccupied ? 1 : 0;
      free_cells += r->cell(lx, ly) == GridCell::kFree ? 1 : 0;
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(occupied, g->occupied_cells());
  EXPECT_GT(free_cells, 100);
  // A cell's state in the file is the grid's at the same odometry point.
  const double eye = 1.5 + g->config().mount_forward_m;
  const double wx = pose.x_m + eye * std::cos(pose.yaw_rad);
  const double wy = pose.y_m + eye * std::sin(pose.yaw_rad);
  const int ix = static_cast<int>(std::floor((wx - r->origin_x_m) / r->resolution_m));
  const int iy = static_cast<int>(std::floor((wy - r->origin_y_m) / r->resolution_m));
  EXPECT_TRUE(g->occupied_at(wx, wy));
  EXPECT_EQ(r->cell(ix, iy), GridCell::kOccupied);
  EXPECT_EQ(r->cell(-1, 0), GridCell::kUnknown);  // off the window

  const auto all = parallax::hil::read_grid_dir(dir.string());
  ASSERT_EQ(all.size(), 3U);
  EXPECT_EQ(all[0].stem, "grid_t003");
  EXPECT_EQ(all[1].stem, "grid_t012");
  EXPECT_EQ(all[2].stem, "grid_end");
  EXPECT_TRUE(parallax::hil::read_grid_dir((dir / "none").string()).empty());
}

TEST(GridFile, ATruncatedOrForeignFileIsRefused) {
  const fs::path dir = temp_dir("parallax_hil_grid_bad_test");
  auto g = grid_with_wall({0.0, 0.0, 0.0});
  auto s = std::make_unique<mapping::GridSnapshot>();
  ASSERT_TRUE(mapping::take_grid_snapshot(*g, 1.0, {}, *s));
  ASSERT_TRUE(mapping::write_grid_files(dir.c_str(), "grid_end", *s, 0.0, "end"));
  fs::resize_file(dir / "grid_end.pgm", fs::file_size(dir / "grid_end.pgm") - 10);
  std::string err;
  EXPECT_FALSE(parallax::hil::read_grid_file((dir / "grid_end.json").string(), err));
  EXPECT_NE(err.find("size"), std::string::npos) << err;
  {
    std::ofstream f(dir / "other.json");
    f << R"({"format": "something else"})";
  }
  EXPECT_FALSE(parallax::hil::read_grid_file((dir / "other.json").string(), err));
  EXPECT_TRUE(parallax::hil::read_grid_dir(dir.string()).empty());
}

parallax::sim::World empty_world() {
  parallax::sim::World w;
  w.name = "empty";
  w.start = {0.5, 0.5, 0.0};
  w.goal_m = {5.5, 5.5};
  return w;
}

// A 6 x 6 m grid of 0.1 m cells at the world's origin: free for x in [2, 3), y in [4, 5),
// occupied for x in [4, 4.5), y in [2, 2.5), unknown elsewhere.
FirmwareGrid test_grid() {
  FirmwareGrid g;
  g.kind = "end";
  g.resolution_m = 0.1;
  g.width = 60;
  g.height = 60;
  g.occupied_units = 10;
  g.units.assign(60 * 60, 0);
  for (int iy = 0; iy < 60; ++iy) {
    for (int ix = 0; ix < 60; ++ix) {
      std::int8_t& u = g.units[static_cast<std::size_t>(iy * 60 + ix)];
      if (ix >= 20 && ix < 30 && iy >= 40 && iy < 50) u = -30;
      if (ix >= 40 && ix < 45 && iy >= 20 && iy < 25) u = 40;
    }
  }
  return g;
}

cv::Vec3b px_at(const cv::Mat& img, double x_m, double y_m, double size_y_m = 6.0) {
  // hil_plots' placement: origin at (50, 70 + size_y * 100), 100 px/m.
  return img.at<cv::Vec3b>(static_cast<int>(70 + (size_y_m - y_m) * 100),
                           static_cast<int>(50 + x_m * 100));
}

std::vector<TelemetryRecord> decisions(bool with_map_fields, bool subgoal) {
  std::vector<TelemetryRecord> out;
  for (int i = 0; i < 30; ++i) {
    TelemetryRecord r;
    r.t_s = 0.1 * i;
    r.has_pose = true;
    r.x_m = 0.5 + 0.05 * i;
    r.y_m = 0.5 + 0.05 * i;
    r.yaw_rad = 0.785;
    if (with_map_fields) {
      r.has_target = true;
      r.target_x_m = subgoal ? 1.5 : 5.5;
      r.target_y_m = subgoal ? 3.5 : 5.5;
      r.subgoal_active = subgoal;
      r.plan = subgoal ? "reached" : "no_map";
      r.shield = "clear";
    }
    out.push_back(r);
  }
  return out;
}

TEST(MissionMap, WithoutAGridOrASubgoalTheMapIsUnchanged) {
  const fs::path dir = temp_dir("parallax_hil_map_plain_test");
  const auto world = empty_world();
  const std::vector<Eigen::Vector2d> path{{0.5, 0.5}, {2.0, 2.0}};
  // Telemetry of a memory policy (target = goal, no subgoal) against lines without them.
  ASSERT_EQ(parallax::hil::write_mission_map(world, path, decisions(false, false), "t",
                                             (dir / "old.png").string()),
            "");
  ASSERT_EQ(parallax::hil::write_mission_map(world, path, decisions(true, false), "t",
                                             (dir / "memory.png").string()),
            "");
  const cv::Mat a = cv::imread((dir / "old.png").string());
  const cv::Mat b = cv::imread((dir / "memory.png").string());
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  // An empty grid layer draws nothing either.
  parallax::sim::MapImageOptions with_empty;
  with_empty.grid.label = "x";
  EXPECT_EQ(cv::norm(parallax::sim::render_map(world), parallax::sim::render_map(world, with_empty),
                     cv::NORM_INF),
            0.0);
}

TEST(MissionMap, DrawsTheGridUnderTheWorldAndTheSubgoals) {
  const fs::path dir = temp_dir("parallax_hil_map_grid_test");
  const auto world = empty_world();
  const std::vector<Eigen::Vector2d> path{{0.5, 0.5}, {2.0, 2.0}};
  const FirmwareGrid grid = test_grid();
  ASSERT_EQ(parallax::hil::write_mission_map(world, path, decisions(true, false), "t",
                                             (dir / "plain.png").string()),
            "");
  ASSERT_EQ(parallax::hil::write_mission_map(world, path, decisions(true, false), "t",
                                             (dir / "grid.png").string(), &grid),
            "");
  ASSERT_EQ(parallax::hil::write_mission_map(world, path, decisions(true, true), "t",
                                             (dir / "subgoal.png").string(), &grid),
            "");
  const cv::Mat plain = cv::imread((dir / "plain.png").string());
  const cv::Mat img = cv::imread((dir / "grid.png").string());
  const cv::Mat sub = cv::imread((dir / "subgoal.png").string());
  ASSERT_FALSE(img.empty());
  const cv::Vec3b free_px = px_at(img, 2.55, 4.55);
  const cv::Vec3b occ_px = px_at(img, 4.25, 2.25);
  const cv::Vec3b unknown_px = px_at(img, 3.55, 1.45);
  const cv::Vec3b floor_px = px_at(plain, 3.55, 1.45);
  EXPECT_GT(free_px[1], floor_px[1]) << "free is lighter than the bare floor";
  EXPECT_LT(unknown_px[1], floor_px[1]) << "unknown is darker than the bare floor";
  EXPECT_LT(occ_px[1], 80) << "occupied is dark";
  EXPECT_GT(occ_px[0], occ_px[1]) << "and purple";
  EXPECT_GT(occ_px[2], occ_px[1]);
  // The subgoal marks: the subgoal ring at (1.5, 3.5), none without a subgoal.
  const cv::Rect around(50 + 150 - 10, 70 + 250 - 10, 20, 20);
  const cv::Vec3b bg = px_at(img, 1.5, 3.5);
  EXPECT_EQ(cv::norm(img(around), cv::Mat(around.size(), CV_8UC3, cv::Scalar(bg[0], bg[1], bg[2])),
                     cv::NORM_INF),
            0.0)
      << "nothing drawn there without a subgoal";
  EXPECT_GT(cv::norm(sub(around), img(around), cv::NORM_INF), 50.0) << "the subgoal's ring";
}

// Pixels within 30 of `bgr` in every channel, inside `roi`.
int count_colour(const cv::Mat& img, const cv::Rect& roi, cv::Vec3b bgr) {
  int n = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += std::abs(p[0] - bgr[0]) < 30 && std::abs(p[1] - bgr[1]) < 30 &&
           std::abs(p[2] - bgr[2]) < 30;
    }
  }
  return n;
}

// The firmware's tracks ("people") on the map: a person tracked walking +x at 0.8 m/s along
// y = 4 from x = 1 for 3 s: its trail and marks in the track colour, its predicted path (1 s
// ahead of its last position: to x = 4.2) drawn beyond where it was ever seen, and nothing in
// the track colour without the field.
TEST(MissionMap, DrawsTheTrackedPeopleWithVelocityAndPredictedPath) {
  const fs::path dir = temp_dir("parallax_hil_map_people_test");
  const auto world = empty_world();
  const std::vector<Eigen::Vector2d> path{{0.5, 0.5}, {2.0, 2.0}};
  std::vector<TelemetryRecord> with = decisions(true, false);
  for (std::size_t i = 0; i < with.size(); ++i) {
    with[i].has_people = true;
    parallax::hil::TelemetryPerson p;
    p.id = 4;
    p.x_m = 1.0 + 0.08 * static_cast<double>(i);  // 0.8 m/s over the 0.1 s decisions
    p.y_m = 4.0;
    p.vx_m_s = 0.8;
    p.sigma_m = 0.1;
    p.confirmed = i >= 2;
    with[i].people.push_back(p);
  }
  ASSERT_EQ(parallax::hil::write_mission_map(world, path, decisions(true, false), "t",
                                             (dir / "plain.png").string()),
            "");
  ASSERT_EQ(parallax::hil::write_mission_map(world, path, with, "t", (dir / "people.png").string()),
            "");
  const cv::Mat plain = cv::imread((dir / "plain.png").string());
  const cv::Mat img = cv::imread((dir / "people.png").string());
  ASSERT_FALSE(img.empty());
  const cv::Rect arena(50, 70, 600, 600);
  const cv::Vec3b track(150, 20, 230);
  EXPECT_EQ(count_colour(plain, arena, track), 0);
  // Along the walked stretch, x 1..3.3 m at y = 4 (pixels 150..380, row 270).
  EXPECT_GT(count_colour(img, cv::Rect(150, 262, 230, 16), track), 150);
  // Past its last velocity arrow (3.32 m + 0.5 s of 0.8 m/s): only the prediction, x 3.8..4.2
  // m, lighter.
  const cv::Rect ahead(432, 262, 36, 16);
  EXPECT_EQ(count_colour(img, ahead, track), 0);
  EXPECT_GT(cv::norm(img(ahead), plain(ahead), cv::NORM_INF), 50.0) << "the predicted path";
  EXPECT_EQ(
      cv::norm(img(cv::Rect(480, 262, 40, 16)), plain(cv::Rect(480, 262, 40, 16)), cv::NORM_INF),
      0.0)
      << "nothing past the 1 s prediction (4.2 m)";
  // The legend's three rows for the tracks.
  EXPECT_GT(count_colour(img, cv::Rect(650, 70, img.cols - 650, img.rows - 70), track),
            count_colour(plain, cv::Rect(650, 70, img.cols - 650, img.rows - 70), track) + 100);
}

TEST(FrameStrip, ShowsTheSubgoalsHeading) {
  const auto& cam = parallax::config::kDefaultRobot.camera;
  const cv::Mat blank(cam.height_px * 2, cam.width_px * 2, CV_8UC3, cv::Scalar(0, 0, 0));
  TelemetryRecord r;
  r.has_pose = true;
  r.has_target = true;
  r.target_x_m = 3.0;  // straight ahead of the robot at the origin, heading +x
  r.target_y_m = 0.0;
  cv::Mat tile = blank.clone();
  parallax::hil::draw_subgoal_heading(tile, r, 2.0);
  EXPECT_EQ(cv::norm(tile, blank, cv::NORM_INF), 0.0) << "no subgoal active: nothing drawn";
  r.subgoal_active = true;
  parallax::hil::draw_subgoal_heading(tile, r, 2.0);
  const int cx = static_cast<int>(cam.cx_px() * 2);
  const cv::Rect centre(cx - 3, 40, 7, cam.height_px);
  EXPECT_GT(cv::countNonZero(tile(centre).reshape(1)), 20) << "a line at the image centre";
  // Behind on the left: an arrow at the left edge, nothing at the centre.
  r.target_x_m = -1.0;
  r.target_y_m = 2.0;
  tile = blank.clone();
  parallax::hil::draw_subgoal_heading(tile, r, 2.0);
  const cv::Rect left_edge(0, cam.height_px - 10, 50, 20);
  const cv::Rect right_edge(cam.width_px * 2 - 50, cam.height_px - 10, 50, 20);
  EXPECT_GT(cv::countNonZero(tile(left_edge).reshape(1)), 20);
  EXPECT_EQ(cv::countNonZero(tile(right_edge).reshape(1)), 0);
}

}  // namespace
