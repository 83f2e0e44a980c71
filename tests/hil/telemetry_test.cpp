// Telemetry lines, matching decisions to saved frames, projecting detections into the
// world, and the histogram bins of a firmware report.
#include "tools/hil/telemetry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "firmware/config/robot_params.hpp"
#include "tools/hil/hil_plots.hpp"

namespace {

using nlohmann::json;
using parallax::hil::parse_telemetry;
using parallax::hil::TelemetryRecord;

TEST(Telemetry, ParsesTheAgreedFields) {
  const auto r = parse_telemetry(json::parse(R"({
    "t": 1.25, "frame": 13, "pose": {"x": 1.0, "y": 2.0, "yaw": 0.5}, "state": [0,0,0,0,0,0,0],
    "q": [1,2,3,4,5], "action": 2, "v": 0.4, "w": -0.75, "supervisor": "RUN",
    "detections": [{"class": "person", "score": 0.9, "box": [10, 20, 50, 120], "distance": 2.5},
                   {"class": 2, "score": 0.6, "box": {"x0": 1, "y0": 2, "x1": 3, "y1": 4}}]
  })"));
  EXPECT_DOUBLE_EQ(r.t_s, 1.25);
  ASSERT_TRUE(r.frame.has_value());
  EXPECT_EQ(*r.frame, 13U);
  EXPECT_TRUE(r.has_pose);
  EXPECT_DOUBLE_EQ(r.y_m, 2.0);
  EXPECT_DOUBLE_EQ(r.yaw_rad, 0.5);
  EXPECT_EQ(r.supervisor, "RUN");
  EXPECT_EQ(r.action, 2);
  EXPECT_DOUBLE_EQ(r.w_rad_s, -0.75);
  ASSERT_EQ(r.detections.size(), 2U);
  EXPECT_EQ(r.detections[0].class_name, "person");
  EXPECT_DOUBLE_EQ(r.detections[0].x1, 50.0);
  EXPECT_DOUBLE_EQ(r.detections[0].distance_m, 2.5);
  EXPECT_EQ(r.detections[1].class_name, "pillar");  // class id 2
  EXPECT_DOUBLE_EQ(r.detections[1].y1, 4.0);
  EXPECT_LT(r.detections[1].distance_m, 0.0);  // unknown
}

TEST(Telemetry, ParsesTheTrackedPeopleOnlyWhereTheLineHasThem) {
  const auto r = parse_telemetry(json::parse(R"({"kind": "decision", "t": 2.0,
    "people": [{"id": 7, "x": 1.25, "y": -0.5, "vx": 0.8, "vy": -0.1, "sigma": 0.12,
                "confirmed": true},
               {"id": 9, "x": 3.0, "y": 2.0, "vx": 0.0, "vy": 0.0, "sigma": 0.4,
                "confirmed": false}]})"));
  EXPECT_TRUE(r.has_people);
  ASSERT_EQ(r.people.size(), 2U);
  EXPECT_EQ(r.people[0].id, 7U);
  EXPECT_DOUBLE_EQ(r.people[0].x_m, 1.25);
  EXPECT_DOUBLE_EQ(r.people[0].y_m, -0.5);
  EXPECT_DOUBLE_EQ(r.people[0].vx_m_s, 0.8);
  EXPECT_DOUBLE_EQ(r.people[0].vy_m_s, -0.1);
  EXPECT_DOUBLE_EQ(r.people[0].sigma_m, 0.12);
  EXPECT_TRUE(r.people[0].confirmed);
  EXPECT_FALSE(r.people[1].confirmed);
  const auto none = parse_telemetry(json::parse(R"({"kind": "decision", "t": 2.0})"));
  EXPECT_FALSE(none.has_people);
  EXPECT_TRUE(none.people.empty());
  const auto empty = parse_telemetry(json::parse(R"({"kind": "decision", "people": []})"));
  EXPECT_TRUE(empty.has_people);
  EXPECT_TRUE(empty.people.empty());
}

TEST(Telemetry, AcceptsNanosecondsArrayPosesAndASupervisorObject) {
  const auto r = parse_telemetry(json::parse(
      R"({"t_ns": 2500000000, "pose": [3, 4, 1.5], "supervisor": {"state": "DEGRADED"}})"));
  EXPECT_DOUBLE_EQ(r.t_s, 2.5);
  EXPECT_TRUE(r.has_pose);
  EXPECT_DOUBLE_EQ(r.x_m, 3.0);
  EXPECT_EQ(r.supervisor, "DEGRADED");
  EXPECT_FALSE(r.frame.has_value());
}

TEST(Telemetry, GarbageGivesAnEmptyRecordNotACrash) {
  const auto r = parse_telemetry(json::parse(R"([1, 2, 3])"));
  EXPECT_LT(r.t_s, 0.0);
  EXPECT_FALSE(r.has_pose);
  EXPECT_TRUE(r.detections.empty());
}

TEST(RecordForFrame, ByCounterWhenTheFirmwareNamesIt) {
  std::vector<TelemetryRecord> recs(3);
  recs[0].t_s = 0.1, recs[0].frame = 2;
  recs[1].t_s = 0.2, recs[1].frame = 3;
  recs[2].t_s = 0.3, recs[2].frame = 4;
  EXPECT_EQ(parallax::hil::record_for_frame(recs, 3, 0.2, 0.1), &recs[1]);
  EXPECT_EQ(parallax::hil::record_for_frame(recs, 9, 0.8, 0.1), nullptr);
}

TEST(RecordForFrame, ByTimeOtherwise) {
  std::vector<TelemetryRecord> recs(3);
  recs[0].t_s = 0.0;
  recs[1].t_s = 0.1;
  recs[2].t_s = 0.35;
  EXPECT_EQ(parallax::hil::record_for_frame(recs, 2, 0.1, 0.1), &recs[1]);
  EXPECT_EQ(parallax::hil::record_for_frame(recs, 3, 0.2, 0.1), nullptr);  // no decision on it
  EXPECT_EQ(parallax::hil::record_for_frame(recs, 4, 0.3, 0.1), &recs[2]);
}

TEST(ProjectDetection, StraightAheadLandsOnTheOpticalAxis) {
  const auto& cam = parallax::config::kDefaultRobot.camera;
  TelemetryRecord r;
  r.has_pose = true;
  r.x_m = 1.0;
  r.y_m = 1.0;
  r.yaw_rad = M_PI / 2;  // facing north
  parallax::hil::TelemetryDetection d;
  d.x0 = d.x1 = cam.cx_px();
  d.distance_m = 2.0;
  const auto p = parallax::hil::project_detection(r, d);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), 1.0, 1e-9);
  EXPECT_NEAR(p->y(), 1.0 + cam.mount_forward_m + 2.0, 1e-9);
}

TEST(ProjectDetection, RightInTheImageIsRightOfTheRobot) {
  const auto& cam = parallax::config::kDefaultRobot.camera;
  TelemetryRecord r;
  r.has_pose = true;  // at the origin facing east: right is -y
  parallax::hil::TelemetryDetection d;
  d.x0 = d.x1 = cam.cx_px() + cam.fx_px();  // 45° to the right
  d.distance_m = 1.0;
  const auto p = parallax::hil::project_detection(r, d);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), cam.mount_forward_m + 1.0, 1e-9);
  EXPECT_NEAR(p->y(), -1.0, 1e-9);
}

TEST(ProjectDetection, NothingWithoutPoseOrDistance) {
  TelemetryRecord r;
  parallax::hil::TelemetryDetection d;
  d.distance_m = 1.0;
  EXPECT_FALSE(parallax::hil::project_detection(r, d).has_value());
  r.has_pose = true;
  d.distance_m = -1.0;
  EXPECT_FALSE(parallax::hil::project_detection(r, d).has_value());
}

TEST(HistogramBins, ParallelArraysInNanoseconds) {
  const auto bins = parallax::hil::histogram_bins(json::parse(
      R"({"p50_ns": 1, "histogram": {"lower_ns": [1000, 2000], "upper_ns": [2000, 3000], "counts": [5, 7]}})"));
  ASSERT_EQ(bins.size(), 2U);
  EXPECT_DOUBLE_EQ(bins[1].lo_us, 2.0);
  EXPECT_DOUBLE_EQ(bins[1].hi_us, 3.0);
  EXPECT_DOUBLE_EQ(bins[1].count, 7.0);
}

TEST(HistogramBins, ListsOfTriplesOrObjects) {
  EXPECT_EQ(
      parallax::hil::histogram_bins(json::parse(R"({"bins": [[0, 10, 3], [10, 20, 4]]})")).size(),
      2U);
  const auto b = parallax::hil::histogram_bins(
      json::parse(R"({"bins": [{"lo_ns": 5000, "hi_ns": 6000, "count": 9}]})"));
  ASSERT_EQ(b.size(), 1U);
  EXPECT_DOUBLE_EQ(b[0].lo_us, 5.0);
  EXPECT_DOUBLE_EQ(b[0].count, 9.0);
  EXPECT_TRUE(parallax::hil::histogram_bins(json::parse(R"({"p50": 3})")).empty());
}

TEST(LatencyHistogram, WritesAPictureEvenWithoutData) {
  const auto dir = std::filesystem::temp_directory_path() / "parallax_hil_plot_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "latency.png").string();
  std::filesystem::remove(path);
  EXPECT_EQ(parallax::hil::write_latency_histogram(nullptr, {}, nullptr, path), "");
  EXPECT_TRUE(std::filesystem::exists(path));
  std::vector<TelemetryRecord> recs(3);
  recs[0].e2e_us = 100;
  recs[1].e2e_us = 200;
  recs[2].e2e_us = 150;
  EXPECT_EQ(parallax::hil::write_latency_histogram(nullptr, recs, nullptr, path), "");
  const json bars = json::parse(R"({"detect": {"p50": 8000, "p99": 9000, "max": 12000}})");
  EXPECT_EQ(parallax::hil::write_latency_histogram(nullptr, {}, bars, path), "");
  const json fw = json::parse(R"({"end_to_end_latency": {"p50_us": 10000, "histogram": {
      "lower_us": [9000, 10000, 20000], "upper_us": [10000, 11000, 21000], "counts": [5, 120, 15]}}})");
  EXPECT_EQ(parallax::hil::write_latency_histogram(fw, {}, nullptr, path), "");
}

}  // namespace
