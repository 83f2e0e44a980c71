// parallax_bench_subgoal_planner: host time of the subgoal planner
// (firmware/mapping/subgoal_planner.hpp, docs/subgoal-planner.md), default configuration
// (0.20 m footprint, 0.15 m near band, 6000 expansions), on an 8 × 8 m course of 0.15 m posts
// in jittered rows with 0.4–0.9 m gaps and a U-shaped pocket around the start:
//   BM_PlannerSetMap      the snapshot and inflation of a map of cell states (set_map_cells);
//   BM_PlannerSetMapGrid  the same from an OccupancyGrid holding the grid benchmark's scene;
//   BM_PlannerPlan/N      one plan() from the pocket to the far side of the course with a
//                         budget of N expansions (the default 6000, and unbounded);
//   BM_PlannerPlanBudget  one plan() toward an enclosed goal: the whole budget is spent;
//   BM_PlannerFrame       set_map_cells + plan at the budget, what one decision pays;
//   BM_FrameWithPlanner   one perception frame as issue's timing target counts it: the grid
//                         update (band + 8 boxes), the sectors, set_map(grid), a plan at the
//                         budget and 50 clearance queries (the shield's rollout).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/mapping/occupancy_grid.hpp"
#include "firmware/mapping/subgoal_planner.hpp"

namespace {

namespace pm = parallax::mapping;

constexpr double kRes = 0.05;
constexpr int kOrigin = -100;  // the window spans [-5, 5) m

struct Course {
  std::vector<pm::CellState> cells;
  int posts = 0;
  void set(double x, double y) {
    const int lx = static_cast<int>(std::floor(x / kRes)) - kOrigin;
    const int ly = static_cast<int>(std::floor(y / kRes)) - kOrigin;
    if (lx < 0 || ly < 0 || lx >= pm::kGridSideCells || ly >= pm::kGridSideCells) return;
    cells[static_cast<std::size_t>(ly * pm::kGridSideCells + lx)] = pm::CellState::kOccupied;
  }
  void post(double cx, double cy) {
    ++posts;
    for (double y = cy - 0.075; y <= cy + 0.075; y += 0.02)
      for (double x = cx - 0.075; x <= cx + 0.075; x += 0.02)
        if (std::hypot(x - cx, y - cy) <= 0.075) set(x, y);
  }
  void wall(double x0, double y0, double x1, double y1) {
    for (int k = 0; k <= 200; ++k)
      set(x0 + (x1 - x0) * k / 200.0, y0 + (y1 - y0) * k / 200.0);
  }
  // Rows of posts every 0.9 m across [-4, 4]², jittered by a fixed LCG; the pocket around
  // the start at (-3.5, 0) is open backwards (−x) and closed toward the goal.
  Course() : cells(static_cast<std::size_t>(pm::kGridCells), pm::CellState::kFree) {
    std::uint32_t s = 12345U;
    const auto rnd = [&s]() {
      s = s * 1664525U + 1013904223U;
      return static_cast<double>(s >> 8) / 16777216.0;
    };
    for (double x = -2.4; x <= 4.0; x += 0.9)
      for (double y = -4.0; y <= 4.0;) {
        post(x + 0.2 * (rnd() - 0.5), y);
        y += 0.55 + 0.5 * rnd();  // centre spacing: gaps of 0.4–0.9 m between surfaces
      }
    wall(-2.8, -0.9, -2.8, 0.9);
    wall(-4.2, 0.9, -2.8, 0.9);
    wall(-4.2, -0.9, -2.8, -0.9);
  }
};

const Course& course() {
  static const Course c;
  return c;
}

constexpr pm::GridPose kStart{-3.488, 0.013, 0.0};
constexpr double kGoalX = 4.4;
constexpr double kGoalY = 0.213;

void BM_PlannerSetMap(benchmark::State& state) {
  auto p = std::make_unique<pm::SubgoalPlanner>();
  for (auto _ : state)
    benchmark::DoNotOptimize(p->set_map_cells(course().cells, kOrigin, kOrigin, kRes));
  state.counters["posts"] = course().posts;
  int occupied = 0;
  for (const pm::CellState c : course().cells)
    occupied += c == pm::CellState::kOccupied ? 1 : 0;
  state.counters["occupied_cells"] = occupied;
}
BENCHMARK(BM_PlannerSetMap)->Unit(benchmark::kMicrosecond);

void BM_PlannerPlan(benchmark::State& state) {
  pm::PlannerConfig c;
  c.max_expansions = static_cast<int>(state.range(0));
  auto p = std::make_unique<pm::SubgoalPlanner>(c);
  (void)p->set_map_cells(course().cells, kOrigin, kOrigin, kRes);
  pm::PlanResult r;
  for (auto _ : state) {
    r = p->plan(kStart, kGoalX, kGoalY);
    benchmark::DoNotOptimize(r);
  }
  state.counters["expansions"] = r.expansions;
  state.counters["reached"] = r.status == pm::PlanStatus::kReached ? 1 : 0;
  state.counters["path_m"] = r.path_length_m;
  state.counters["subgoal_x"] = r.subgoal_x_m;
}
BENCHMARK(BM_PlannerPlan)->Arg(6000)->Arg(pm::kGridCells)->Unit(benchmark::kMicrosecond);

void BM_PlannerPlanBudget(benchmark::State& state) {
  Course enclosed = course();
  for (int k = 0; k < 720; ++k) {  // a ring of 0.5 m around the goal
    const double a = 2.0 * 3.14159265358979 * k / 720.0;
    enclosed.set(kGoalX - 0.6 + 0.5 * std::cos(a), kGoalY + 0.5 * std::sin(a));
  }
  auto p = std::make_unique<pm::SubgoalPlanner>();
  (void)p->set_map_cells(enclosed.cells, kOrigin, kOrigin, kRes);
  pm::PlanResult r;
  for (auto _ : state) {
    r = p->plan(kStart, kGoalX - 0.6, kGoalY);
    benchmark::DoNotOptimize(r);
  }
  state.counters["expansions"] = r.expansions;
  state.counters["partial"] = r.status == pm::PlanStatus::kPartial ? 1 : 0;
}
BENCHMARK(BM_PlannerPlanBudget)->Unit(benchmark::kMicrosecond);

void BM_PlannerFrame(benchmark::State& state) {
  auto p = std::make_unique<pm::SubgoalPlanner>();
  for (auto _ : state) {
    (void)p->set_map_cells(course().cells, kOrigin, kOrigin, kRes);
    benchmark::DoNotOptimize(p->plan(kStart, kGoalX, kGoalY));
  }
}
BENCHMARK(BM_PlannerFrame)->Unit(benchmark::kMicrosecond);

// The grid benchmark's scene: a band with clutter at 0.6–4.5 m and 8 boxes, the robot on a
// 1.5 m circle.
constexpr int kColumns = 320;
struct Scene {
  std::array<float, kColumns> band{};
  explicit Scene(int k) {
    for (int u = 0; u < kColumns; ++u) {
      const int phase = (u + 7 * k) % 64;
      band[static_cast<std::size_t>(u)] =
          phase < 12 ? 0.0F : static_cast<float>(0.6 + 3.9 * (0.5 + 0.5 * std::sin(0.05 * u + k)));
    }
  }
};
void feed(pm::OccupancyGrid& g, const Scene& s) {
  g.begin_frame();
  g.add_band(s.band, 1);
  for (int b = 0; b < 8; ++b)
    (void)g.add_box(38.0 * b, 38.0 * b + 24.0, 0.8 + 0.45 * b);
}
pm::GridPose pose_at(int k) {
  const double a = 0.05 / 1.5 * k;
  return {1.5 * std::sin(a), 1.5 * (1.0 - std::cos(a)), a};
}
std::unique_ptr<pm::OccupancyGrid> warmed_grid(const std::array<Scene, 4>& scenes) {
  auto g = std::make_unique<pm::OccupancyGrid>();
  for (int k = 0; k < 100; ++k) {
    feed(*g, scenes[static_cast<std::size_t>(k % 4)]);
    g->integrate(pose_at(k), 0.1 * k);
  }
  return g;
}
const std::array<Scene, 4>& scenes() {
  static const std::array<Scene, 4> s{Scene(0), Scene(1), Scene(2), Scene(3)};
  return s;
}

void BM_PlannerSetMapGrid(benchmark::State& state) {
  auto g = warmed_grid(scenes());
  auto p = std::make_unique<pm::SubgoalPlanner>();
  for (auto _ : state) {
    p->set_map(*g);
    benchmark::DoNotOptimize(p->blocked_at(0.0, 0.0));
  }
  state.counters["occupied_cells"] = g->occupied_cells();
}
BENCHMARK(BM_PlannerSetMapGrid)->Unit(benchmark::kMicrosecond);

void BM_FrameWithPlanner(benchmark::State& state) {
  auto g = warmed_grid(scenes());
  auto p = std::make_unique<pm::SubgoalPlanner>();
  int k = 100;
  int expansions = 0;
  double sum = 0.0;
  for (auto _ : state) {
    feed(*g, scenes()[static_cast<std::size_t>(k % 4)]);
    const pm::GridPose pose = pose_at(k);
    g->integrate(pose, 0.1 * k);
    benchmark::DoNotOptimize(g->sectors(pose));
    p->set_map(*g);
    // The goal 4 m ahead, beyond the scene's clutter.
    const pm::PlanResult r = p->plan(pose, pose.x_m + 4.0 * std::cos(pose.yaw_rad),
                                     pose.y_m + 4.0 * std::sin(pose.yaw_rad));
    expansions += r.expansions;
    for (int a = 0; a < 5; ++a)
      for (int j = 1; j <= 10; ++j) {
        const double t = 0.1 * j;
        const double yaw = pose.yaw_rad + (-1.0 + 0.5 * a) * t;
        sum +=
            g->nearest_occupied_m(pose.x_m + 0.4 * t * std::cos(0.5 * (pose.yaw_rad + yaw)),
                                  pose.y_m + 0.4 * t * std::sin(0.5 * (pose.yaw_rad + yaw)), 0.5);
      }
    ++k;
  }
  benchmark::DoNotOptimize(sum);
  state.counters["expansions_per_frame"] =
      static_cast<double>(expansions) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_FrameWithPlanner)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
