// parallax_bench_person_tracker: host time of one person-tracker update
// (mapping::PersonTracker::update, the default robot's camera and the default parameters),
// and of one local-map frame with and without track_people.
//   BM_TrackerUpdate/N      N walkers (1, 4, 8, 16) pacing to and fro across the view at
//                           0.6–1.4 m/s, 2–5 m ahead of a standing robot, each a person box
//                           (columns and near-face depth) plus the dense band (160 columns,
//                           the walkers' exact ray–cylinder depths) for the occlusion test;
//                           200 frames precomputed (20 s at 10 Hz, periodic), run frame after
//                           frame on one tracker, so its tracks are confirmed and live.
//   BM_LocalMapPeople/F     the same frames with 4 walkers through mapping::LocalMap::update
//                           (the firmware's local_map_config_for, subgoal on, goal 4 m ahead)
//                           with track_people F (0: the default path, 1: tracker + masks).
//   BM_PeopleShield/N       what tracking people adds per frame: the tracker's update with N
//                           walkers (1, 4, 8, 16), the forecast (PeopleForecast::update) and
//                           the grid shield with it (mapping::shield_actions, the firmware's
//                           grid_shield_config, the robot at 0.3 m/s); the local map's grid
//                           update is not in it (BM_LocalMapPeople has it).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/robot_configs.hpp"
#include "firmware/mapping/grid_shield.hpp"
#include "firmware/mapping/local_map.hpp"
#include "firmware/mapping/people_forecast.hpp"
#include "firmware/mapping/person_tracker.hpp"

namespace {

namespace pm = parallax::mapping;
namespace pc = parallax::config;

constexpr double kFrame_s = 0.1;
constexpr int kFrames = 200;
constexpr double kBodyRadius_m = 0.2;

struct Camera {
  double w = pc::kDefaultRobot.camera.width_px;
  double fx = 0.5 * w / std::tan(0.5 * pc::kDefaultRobot.camera.hfov_rad);
  double cx = 0.5 * (w - 1.0);
  double mount = pc::kDefaultRobot.camera.mount_forward_m;
};

// Walker i at frame k: depth 2–5 m, pacing over ±(0.55 · depth) (inside the 70° view) with
// a period of 20 s.
void walker(int i, int k, double& x_m, double& y_m) {
  x_m = 2.0 + 3.0 * ((i * 37) % 16) / 15.0;
  const double amp = 0.55 * (x_m - 0.1);
  const double phase = (k + 13 * i) % kFrames / static_cast<double>(kFrames);
  const double tri = phase < 0.5 ? 4.0 * phase - 1.0 : 3.0 - 4.0 * phase;  // -1 … 1 … -1
  y_m = amp * tri;
}

pm::CameraReadings frame(int walkers, int k) {
  const Camera cam;
  pm::CameraReadings r;
  std::vector<double> zs;
  std::vector<double> ls;
  for (int i = 0; i < walkers; ++i) {
    double x = 0.0;
    double y = 0.0;
    walker(i, k, x, y);
    zs.push_back(x - cam.mount);
    ls.push_back(y);
  }
  for (int u = 0; u < static_cast<int>(cam.w); u += 2) {
    const double a = (cam.cx - (u + 0.5)) / cam.fx;
    double best = 0.0;
    for (std::size_t i = 0; i < zs.size(); ++i) {
      const double qa = 1.0 + a * a;
      const double qb = -2.0 * (zs[i] + a * ls[i]);
      const double qc = zs[i] * zs[i] + ls[i] * ls[i] - kBodyRadius_m * kBodyRadius_m;
      const double disc = qb * qb - 4.0 * qa * qc;
      if (disc < 0.0) continue;
      const double d = (-qb - std::sqrt(disc)) / (2.0 * qa);
      if (d > 0.0 && (best == 0.0 || d < best)) best = d;
    }
    r.add_band(static_cast<float>(u), static_cast<float>(u + 1), static_cast<float>(best));
  }
  for (std::size_t i = 0; i < zs.size(); ++i) {
    const double uc = cam.cx - cam.fx * ls[i] / zs[i];
    const double half = cam.fx * kBodyRadius_m / zs[i];
    r.add_box(static_cast<float>(std::max(uc - half, 0.0)),
              static_cast<float>(std::min(uc + half, cam.w - 1.0)),
              static_cast<float>(zs[i] - kBodyRadius_m), pm::BoxKind::kPerson);
  }
  return r;
}

std::vector<pm::CameraReadings> frames(int walkers) {
  std::vector<pm::CameraReadings> v;
  v.reserve(kFrames);
  for (int k = 0; k < kFrames; ++k)
    v.push_back(frame(walkers, k));
  return v;
}

void BM_TrackerUpdate(benchmark::State& state) {
  const int walkers = static_cast<int>(state.range(0));
  const std::vector<pm::CameraReadings> fs = frames(walkers);
  auto tr = std::make_unique<pm::PersonTracker>(
      pm::person_tracker_config_for(pm::grid_config_for(pc::kDefaultRobot)));
  const pm::GridPose robot{0.0, 0.0, 0.0};
  long k = 0;
  for (int i = 0; i < kFrames; ++i, ++k)  // warm up: tracks confirmed
    tr->update(fs[static_cast<std::size_t>(i)], robot, static_cast<double>(k) * kFrame_s);
  for (auto _ : state) {
    tr->update(fs[static_cast<std::size_t>(k % kFrames)], robot, static_cast<double>(k) * kFrame_s);
    ++k;
    benchmark::DoNotOptimize(tr->tracks().data());
  }
  state.counters["confirmed"] = static_cast<double>(tr->confirmed_count());
  state.counters["tracks"] = static_cast<double>(tr->tracks().size());
}
BENCHMARK(BM_TrackerUpdate)->Arg(1)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

void BM_LocalMapPeople(benchmark::State& state) {
  const std::vector<pm::CameraReadings> fs = frames(4);
  pm::LocalMapConfig cfg = pm::local_map_config_for(pc::kDefaultRobot, true, 0.06);
  cfg.track_people = state.range(0) != 0;
  auto map = std::make_unique<pm::LocalMap>(cfg);
  const pm::GridPose robot{0.0, 0.0, 0.0};
  long k = 0;
  for (int i = 0; i < kFrames; ++i, ++k)
    (void)map->update(fs[static_cast<std::size_t>(i)], robot, static_cast<double>(k) * kFrame_s,
                      4.0, 0.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(map->update(fs[static_cast<std::size_t>(k % kFrames)], robot,
                                         static_cast<double>(k) * kFrame_s, 4.0, 0.0));
    ++k;
  }
  state.counters["occupied_cells"] = static_cast<double>(map->grid().occupied_cells());
}
BENCHMARK(BM_LocalMapPeople)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PeopleShield(benchmark::State& state) {
  const std::vector<pm::CameraReadings> fs = frames(static_cast<int>(state.range(0)));
  auto tr = std::make_unique<pm::PersonTracker>(
      pm::person_tracker_config_for(pm::grid_config_for(pc::kDefaultRobot)));
  auto grid = std::make_unique<pm::OccupancyGrid>(pm::grid_config_for(pc::kDefaultRobot));
  pm::PeopleForecast forecast;
  const parallax::control::ShieldConfig sc =
      parallax::control::with_robot(parallax::control::grid_shield_config(), pc::kDefaultRobot);
  const parallax::control::ActionConfig ac =
      parallax::control::with_robot(parallax::control::ActionConfig{}, pc::kDefaultRobot);
  const std::array<float, parallax::control::kActions> q{};
  const pm::GridPose robot{0.0, 0.0, 0.0};
  grid->begin_frame();
  grid->integrate(robot, 0.0);
  long k = 0;
  for (int i = 0; i < kFrames; ++i, ++k)
    tr->update(fs[static_cast<std::size_t>(i)], robot, static_cast<double>(k) * kFrame_s);
  for (auto _ : state) {
    tr->update(fs[static_cast<std::size_t>(k % kFrames)], robot, static_cast<double>(k) * kFrame_s);
    forecast.update(*tr, robot, sc);
    benchmark::DoNotOptimize(
        pm::shield_actions(*grid, {0.0, 0.0, 0.0}, 0.0, 0.3, ac, sc, q, nullptr, 0.0, &forecast));
    ++k;
  }
  state.counters["forecast"] = static_cast<double>(forecast.size());
}
BENCHMARK(BM_PeopleShield)->Arg(1)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
