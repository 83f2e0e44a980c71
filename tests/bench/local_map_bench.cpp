// parallax_bench_local_map: host time of one local-map frame as the perception task runs it
// for an occupancy-grid policy with the subgoal flag (firmware/app/perception_task.cpp):
// the frame's readings into mapping::LocalMap::update (grid: begin_frame, add_readings,
// integrate; sectors(); planner: set_map + plan toward the goal), then the grid shield's
// rollout (mapping::shield_actions) toward the map's target. Configuration: the firmware's
// (local_map_config_for and grid_shield_config for the default robot, this camera's width
// and baseline). Each benchmark runs frame after frame on one map that already holds the
// scene (put back, untimed, every 50 frames or every lap, so that fading does not change
// the scene over a long run); every frame is timed on its own and reported as cpu_p50_us /
// cpu_p99_us / cpu_max_us (thread CPU time) beside the usual mean.
//   BM_LocalMapFrame/demo_room   the budget probe's frame (tests/budget/stage_pipeline.hpp:
//                                the rendered demo room through the stereo pipeline,
//                                perception::camera_readings: dense band, near band, 5
//                                boxes), the robot standing at the start pose, the goal 4 m
//                                ahead behind the crate: the straight way is blocked and the
//                                planner searches every frame;
//   BM_LocalMapFrame/clutter     an ideal band (exact ray–circle depths, every column) in a
//                                field of 0.15 m posts, the robot driving a 1.5 m circle at
//                                5 cm per frame among them, the goal 4 m ahead: recentring,
//                                rays through clutter, plans around posts when one blocks;
//   BM_LocalMapWorst             the planner's worst case: the goal inside a closed ring of
//                                posts (radius 1 m) that the robot has seen all round,
//                                rounding it at 2 m; then standing 1 m from the ring, facing
//                                the goal: no way in, every frame spends the whole budget
//                                (6000 expansions, kPartial). The rest of the frame as above
//                                (an ideal band of every column, the shield).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <memory>
#include <vector>

#include "firmware/config/robot_params.hpp"
#include "firmware/control/action_shield.hpp"
#include "firmware/control/robot_configs.hpp"
#include "firmware/control/state_builder.hpp"
#include "firmware/mapping/grid_shield.hpp"
#include "firmware/mapping/local_map.hpp"
#include "firmware/perception/stereo/camera_readings.hpp"
#include "tests/budget/stage_pipeline.hpp"
#include "tests/unit/mapping/ideal_world.hpp"

namespace {

namespace pb = parallax::budget;
namespace pm = parallax::mapping;
namespace pc = parallax::control;
using parallax::mapping::test::Post;

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto i = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

pb::Pipeline& pipeline() {
  return pb::shared_pipeline(PARALLAX_MODELS_DIR);
}

// One frame of readings and the pose and goal it is seen from.
struct Frame {
  pm::CameraReadings readings{};
  pm::GridPose pose{};
  double goal_x_m = 0.0;
  double goal_y_m = 0.0;
};

// What the perception task runs per frame on the grid.
struct Runner {
  std::unique_ptr<pm::LocalMap> map;
  pc::ShieldConfig shield =
      pc::with_robot(pc::grid_shield_config(), parallax::config::kDefaultRobot);
  pc::ActionConfig actions = pc::with_robot(pc::ActionConfig{}, parallax::config::kDefaultRobot);
  explicit Runner(double baseline_m) {
    pm::LocalMapConfig c = pm::local_map_config_for(
        parallax::config::kDefaultRobot, true, parallax::control::grid_shield_config().margin_m);
    c.grid.image_width_px = pb::kW;
    c.grid.stereo_baseline_m = baseline_m;
    map = std::make_unique<pm::LocalMap>(c);
  }
  pc::ShieldResult frame(const Frame& f, double t_s) {
    const pm::LocalMapView& v = map->update(f.readings, f.pose, t_s, f.goal_x_m, f.goal_y_m);
    const pc::Pose2 pose{f.pose.x_m, f.pose.y_m, f.pose.yaw_rad};
    const pc::GoalRelative goal = pc::goal_relative(pose, v.target_x_m, v.target_y_m);
    constexpr std::array<float, pc::kActions> q{0.1F, 0.4F, 1.0F, 0.4F, 0.1F};
    return pm::shield_actions(map->grid(), pose, goal.heading_error_rad, 0.3, actions, shield, q,
                              nullptr, 0.0);
  }
};

// An ideal dense band (tests/unit/mapping/ideal_world.hpp) as the frame's readings.
void ideal_band(const std::vector<Post>& world, const pm::GridConfig& gc, const pm::GridPose& p,
                pm::CameraReadings& out) {
  out.clear();
  pm::test::ideal_band(world, gc, p, [&](int u, double depth_m) {
    (void)out.add_band(static_cast<float>(u), static_cast<float>(u), static_cast<float>(depth_m));
  });
}

// Runs `frames` cyclically on `r`, one timed frame per iteration. Every `period` frames the
// map is put back to its state at the start (not timed), so that a long run does not fade
// what the scene's earlier frames showed (a standing robot would forget the unseen side of
// an obstacle after 100 s).
void run_frames(benchmark::State& state, Runner& r, const std::vector<Frame>& frames, double t0_s,
                std::size_t period) {
  const auto start = std::make_unique<pm::LocalMap>(*r.map);
  std::vector<double> cpu_us;
  cpu_us.reserve(1 << 16);
  std::size_t k = 0;
  double t = t0_s;
  long expansions = 0;
  long searched = 0;
  long exhausted = 0;
  for (auto _ : state) {
    const Frame& f = frames[k % frames.size()];
    const double c0 = thread_cpu_us();
    const pc::ShieldResult s = r.frame(f, t);
    const double c1 = thread_cpu_us();
    benchmark::DoNotOptimize(s);
    if (cpu_us.size() < cpu_us.capacity()) cpu_us.push_back(c1 - c0);
    const pm::PlanResult& plan = r.map->view().plan;
    expansions += plan.expansions;
    searched += plan.expansions > 0 ? 1 : 0;
    exhausted += plan.status == pm::PlanStatus::kPartial ? 1 : 0;
    ++k;
    t += pb::kMapFramePeriod_s;
    if (k == period) {
      state.PauseTiming();
      *r.map = *start;
      k = 0;
      t = t0_s;
      state.ResumeTiming();
    }
  }
  const auto n = static_cast<double>(std::max<std::int64_t>(state.iterations(), 1));
  state.counters["cpu_p50_us"] = quantile(cpu_us, 0.50);
  state.counters["cpu_p99_us"] = quantile(cpu_us, 0.99);
  state.counters["cpu_max_us"] =
      cpu_us.empty() ? 0.0 : *std::max_element(cpu_us.begin(), cpu_us.end());
  state.counters["expansions_per_frame"] = static_cast<double>(expansions) / n;
  state.counters["frames_searched"] = static_cast<double>(searched) / n;
  state.counters["frames_budget_exhausted"] = static_cast<double>(exhausted) / n;
  state.counters["occupied_cells"] = r.map->grid().occupied_cells();
  state.counters["band_readings"] = static_cast<double>(frames[0].readings.band_count);
  state.counters["box_readings"] = static_cast<double>(frames[0].readings.box_count);
}

double baseline_m() {
  return pipeline().map->config().grid.stereo_baseline_m;
}

void BM_LocalMapFrameDemoRoom(benchmark::State& state) {
  pb::Pipeline& p = pipeline();
  std::vector<Frame> frames(1);
  parallax::perception::camera_readings(p.depth, p.detections, frames[0].readings);
  frames[0].pose = pb::kMapPose;
  frames[0].goal_x_m = pb::kMapGoalX_m;
  frames[0].goal_y_m = pb::kMapGoalY_m;
  Runner r(baseline_m());
  for (int k = 0; k < pb::kMapFramesBefore; ++k)  // as the probe's map: 1 s of frames
    (void)r.frame(frames[0], pb::kMapFramePeriod_s * k);
  run_frames(state, r, frames, pb::kMapFramePeriod_s * pb::kMapFramesBefore, 50);
}
BENCHMARK(BM_LocalMapFrameDemoRoom)
    ->Name("BM_LocalMapFrame/demo_room")
    ->Unit(benchmark::kMicrosecond);

void BM_LocalMapFrameClutter(benchmark::State& state) {
  // Posts in jittered rings inside and outside the robot's 1.5 m circle (fixed LCG), none
  // within 0.35 m of the path.
  std::vector<Post> world;
  std::uint32_t s = 4242U;
  const auto rnd = [&s]() {
    s = s * 1664525U + 1013904223U;
    return static_cast<double>(s >> 8) / 16777216.0;
  };
  for (const double ring : {0.6, 0.95, 2.05, 2.5, 3.1, 3.8}) {
    for (double a = 0.0; a < 2.0 * M_PI; a += (0.5 + 0.4 * rnd()) / ring) {
      const double rr = ring + 0.1 * (rnd() - 0.5);
      world.push_back({rr * std::sin(a), 1.5 - rr * std::cos(a), 0.075});
    }
  }
  Runner r(baseline_m());
  const pm::GridConfig& gc = r.map->config().grid;
  // The circle of radius 1.5 m about (0, 1.5), driven counter-clockwise at 5 cm per frame.
  const int n = static_cast<int>(std::lround(2.0 * M_PI * 1.5 / 0.05));
  std::vector<Frame> frames(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    Frame& f = frames[static_cast<std::size_t>(k)];
    f.pose = {1.5 * std::sin(a), 1.5 - 1.5 * std::cos(a), a};
    f.goal_x_m = f.pose.x_m + 4.0 * std::cos(a);
    f.goal_y_m = f.pose.y_m + 4.0 * std::sin(a);
    ideal_band(world, gc, f.pose, f.readings);
  }
  for (int k = 0; k < n; ++k)  // one lap first: the grid holds what a lap sees
    (void)r.frame(frames[static_cast<std::size_t>(k)], pb::kMapFramePeriod_s * k);
  run_frames(state, r, frames, pb::kMapFramePeriod_s * n, frames.size());
  state.counters["posts"] = static_cast<double>(world.size());
}
BENCHMARK(BM_LocalMapFrameClutter)->Name("BM_LocalMapFrame/clutter")->Unit(benchmark::kMicrosecond);

void BM_LocalMapWorst(benchmark::State& state) {
  // A closed ring of posts of radius 1 m about the goal (2.5, 0), a post every 0.1 m.
  constexpr double kGoalX = 2.5;
  constexpr double kGoalY = 0.0;
  std::vector<Post> world;
  for (int k = 0; k < 63; ++k) {
    const double a = 2.0 * M_PI * k / 63.0;
    world.push_back({kGoalX + std::cos(a), kGoalY + std::sin(a), 0.07});
  }
  Runner r(baseline_m());
  const pm::GridConfig& gc = r.map->config().grid;
  Frame f;
  f.goal_x_m = kGoalX;
  f.goal_y_m = kGoalY;
  // Round the ring at 2 m facing its centre, 0.1 m per frame, ending where it started
  // (0.5, 0), facing the goal.
  const int n = 126;
  for (int k = 0; k <= n; ++k) {
    const double a = M_PI + 2.0 * M_PI * k / n;
    f.pose = {kGoalX + 2.0 * std::cos(a), kGoalY + 2.0 * std::sin(a), a - M_PI};
    ideal_band(world, gc, f.pose, f.readings);
    (void)r.frame(f, pb::kMapFramePeriod_s * k);
  }
  run_frames(state, r, std::vector<Frame>{f}, pb::kMapFramePeriod_s * (n + 1), 50);
}
BENCHMARK(BM_LocalMapWorst)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
