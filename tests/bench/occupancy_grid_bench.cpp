// parallax_bench_occupancy_grid: host time of the occupancy grid's per-frame work
// (firmware/mapping, docs/occupancy-grid.md) on a cluttered scene, default configuration
// (200 × 200 cells of 5 cm, 160 rays):
//   BM_GridUpdate    one frame: a 320-column dense band (full-resolution columns, the
//                    band's worst case) and 8 boxes binned into rays, decay, recentring
//                    and the ray casting, the robot driving 5 cm and turning each frame;
//   BM_GridRecentre  the window following a robot that moves one cell diagonally per
//                    frame (a row and a column enter), no readings;
//   BM_GridSectors   the five sector distances from a grid holding the scene;
//   BM_GridFrame     all three of one frame, what the perception job would pay;
//   BM_GridClearance50  50 nearest_occupied_m() queries of radius 0.5 m along 5 arcs of
//                    10 poses (what rolling 5 actions 1 s ahead against the grid costs);
//   BM_GridShieldOpen    mapping::shield_actions (grid_shield_config(), 5 actions × up to
//                    4 speed levels × 10 samples, reach 0.30 m) at 0.3 m/s, the scene's
//                    16 frames seen from where the robot stands;
//   BM_GridShieldBlocked the same with a wall 0.25 m ahead of the robot's centre, seen in
//                    the last frame: nothing is free, every speed level and every turn in
//                    place is rolled before it stops.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <memory>

#include "firmware/mapping/grid_shield.hpp"
#include "firmware/mapping/occupancy_grid.hpp"

namespace {

namespace pm = parallax::mapping;

constexpr int kColumns = 320;
constexpr int kBoxes = 8;

// A band that sees clutter at 0.6–4.5 m with gaps of nothing, and 8 boxes.
struct Scene {
  std::array<float, kColumns> band{};
  std::array<std::array<double, 3>, kBoxes> boxes{};
  explicit Scene(int k) {
    for (int u = 0; u < kColumns; ++u) {
      const int phase = (u + 7 * k) % 64;
      band[static_cast<std::size_t>(u)] =
          phase < 12 ? 0.0F : static_cast<float>(0.6 + 3.9 * (0.5 + 0.5 * std::sin(0.05 * u + k)));
    }
    for (int b = 0; b < kBoxes; ++b)
      boxes[static_cast<std::size_t>(b)] = {38.0 * b, 38.0 * b + 24.0, 0.8 + 0.45 * b};
  }
};

void feed(pm::OccupancyGrid& g, const Scene& s) {
  g.begin_frame();
  g.add_band(s.band, 1);
  for (const auto& b : s.boxes)
    (void)g.add_box(b[0], b[1], b[2]);
}

// The robot drives a 1.5 m radius circle at 5 cm per frame.
pm::GridPose pose_at(int k) {
  const double a = 0.05 / 1.5 * k;
  return {1.5 * std::sin(a), 1.5 * (1.0 - std::cos(a)), a};
}

std::unique_ptr<pm::OccupancyGrid> warmed_grid(std::array<Scene, 16>*& scenes) {
  static std::array<Scene, 16> storage{
      Scene(0), Scene(1), Scene(2),  Scene(3),  Scene(4),  Scene(5),  Scene(6),  Scene(7),
      Scene(8), Scene(9), Scene(10), Scene(11), Scene(12), Scene(13), Scene(14), Scene(15)};
  scenes = &storage;
  auto g = std::make_unique<pm::OccupancyGrid>();
  for (int k = 0; k < 100; ++k) {
    feed(*g, storage[static_cast<std::size_t>(k % 16)]);
    g->integrate(pose_at(k), 0.1 * k);
  }
  return g;
}

void BM_GridUpdate(benchmark::State& state) {
  std::array<Scene, 16>* scenes = nullptr;
  auto g = warmed_grid(scenes);
  int k = 100;
  for (auto _ : state) {
    feed(*g, (*scenes)[static_cast<std::size_t>(k % 16)]);
    g->integrate(pose_at(k), 0.1 * k);
    ++k;
  }
  state.counters["occupied_cells"] = g->occupied_cells();
}
BENCHMARK(BM_GridUpdate)->Unit(benchmark::kMicrosecond);

void BM_GridRecentre(benchmark::State& state) {
  std::array<Scene, 16>* scenes = nullptr;
  auto g = warmed_grid(scenes);
  double x = 0.0;
  double t = 10.0;
  for (auto _ : state) {
    x += 0.05;
    g->integrate({x, x, 0.7}, t);
    t += 0.1;
  }
  state.counters["cells_per_frame"] =
      static_cast<double>(g->counters().cells_recentred) / g->counters().frames;
}
BENCHMARK(BM_GridRecentre)->Unit(benchmark::kMicrosecond);

void BM_GridSectors(benchmark::State& state) {
  std::array<Scene, 16>* scenes = nullptr;
  auto g = warmed_grid(scenes);
  const pm::GridPose p = pose_at(99);
  double sum = 0.0;
  for (auto _ : state) {
    const pm::SectorRanges s = g->sectors(p);
    benchmark::DoNotOptimize(s);
    sum += s.nearest_m[2];
  }
  benchmark::DoNotOptimize(sum);
  state.counters["occupied_cells"] = g->occupied_cells();
}
BENCHMARK(BM_GridSectors)->Unit(benchmark::kMicrosecond);

void BM_GridFrame(benchmark::State& state) {
  std::array<Scene, 16>* scenes = nullptr;
  auto g = warmed_grid(scenes);
  int k = 100;
  for (auto _ : state) {
    feed(*g, (*scenes)[static_cast<std::size_t>(k % 16)]);
    const pm::GridPose p = pose_at(k);
    g->integrate(p, 0.1 * k);
    benchmark::DoNotOptimize(g->sectors(p));
    ++k;
  }
}
BENCHMARK(BM_GridFrame)->Unit(benchmark::kMicrosecond);

void BM_GridClearance50(benchmark::State& state) {
  std::array<Scene, 16>* scenes = nullptr;
  auto g = warmed_grid(scenes);
  const pm::GridPose p = pose_at(99);
  double sum = 0.0;
  for (auto _ : state) {
    for (int a = 0; a < 5; ++a) {
      const double w = -1.0 + 0.5 * a;  // rad/s
      for (int k = 1; k <= 10; ++k) {
        const double t = 0.1 * k;
        const double yaw = p.yaw_rad + w * t;
        const double x = p.x_m + 0.4 * t * std::cos(0.5 * (p.yaw_rad + yaw));
        const double y = p.y_m + 0.4 * t * std::sin(0.5 * (p.yaw_rad + yaw));
        sum += g->nearest_occupied_m(x, y, 0.5);
      }
    }
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_GridClearance50)->Unit(benchmark::kMicrosecond);

void shield_bench(benchmark::State& state, bool blocked) {
  // The clutter scene seen from a standing robot (obstacles 0.6–4.5 m ahead of the eye).
  std::array<Scene, 16>* scenes = nullptr;
  (void)warmed_grid(scenes);
  auto g = std::make_unique<pm::OccupancyGrid>();
  const pm::GridPose p{0.0, 0.0, 0.0};
  for (int k = 0; k < 16; ++k) {
    feed(*g, (*scenes)[static_cast<std::size_t>(k)]);
    g->integrate(p, 0.1 * k);
  }
  if (blocked) {  // a wall across the whole view, 0.15 m ahead of the eye
    g->begin_frame();
    for (int u = 0; u < g->config().image_width_px; ++u)
      (void)g->add_band_column(u, u, 0.15);
    g->integrate(p, 2.0);
  }
  const parallax::control::Pose2 pose{p.x_m, p.y_m, p.yaw_rad};
  constexpr parallax::control::ShieldConfig c = parallax::control::grid_shield_config();
  constexpr std::array<float, parallax::control::kActions> q{0, 1, 5, 1, 0};
  int stopped = 0;
  int safe = 0;
  for (auto _ : state) {
    const parallax::control::ShieldResult r =
        pm::shield_actions(*g, pose, 0.2, 0.3, parallax::control::ActionConfig{}, c, q);
    benchmark::DoNotOptimize(r);
    stopped = r.stopped ? 1 : 0;
    safe = r.any_safe ? 1 : 0;
  }
  state.counters["stopped"] = stopped;
  state.counters["any_safe"] = safe;
}
void BM_GridShieldOpen(benchmark::State& state) {
  shield_bench(state, false);
}
void BM_GridShieldBlocked(benchmark::State& state) {
  shield_bench(state, true);
}
BENCHMARK(BM_GridShieldOpen)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GridShieldBlocked)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
