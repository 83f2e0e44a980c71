// Costs of the world code the simulator calls often: collision queries every plant step,
// planning once per episode, generating a random world once per episode.
#include <benchmark/benchmark.h>

#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/contact.hpp"
#include "sim_hal/world/grid_planner.hpp"
#include "sim_hal/world/make_world.hpp"
#include "sim_hal/world/walkers.hpp"

namespace parallax::sim {
namespace {

World world_of(const char* spec) {
  return *make_world(spec).world;
}

void BM_PlanPaper6x6(benchmark::State& s) {
  const World w = world_of("paper6x6");
  for (auto _ : s)
    benchmark::DoNotOptimize(plan_start_to_goal(w).length_m);
}
BENCHMARK(BM_PlanPaper6x6)->Unit(benchmark::kMillisecond);

void BM_PlanPaper7x10(benchmark::State& s) {
  const World w = world_of("paper7x10");
  for (auto _ : s)
    benchmark::DoNotOptimize(plan_start_to_goal(w).length_m);
}
BENCHMARK(BM_PlanPaper7x10)->Unit(benchmark::kMillisecond);

void BM_MakeRandomWorld(benchmark::State& s) {
  std::uint64_t seed = 0;
  for (auto _ : s)
    benchmark::DoNotOptimize(make_world("random:" + std::to_string(seed++)).ok());
}
BENCHMARK(BM_MakeRandomWorld)->Unit(benchmark::kMillisecond);

// One 10 ms plant step at 0.5 m/s among 12 obstacles, 3 of them walking.
void BM_FirstContactStep(benchmark::State& s) {
  const World w = world_of("random:3,size=8x8,obstacles=12,moving=3");
  double t = 0.0;
  for (auto _ : s) {
    const Eigen::Vector2d p(1.0 + std::fmod(0.5 * t, 6.0), 1.0);
    benchmark::DoNotOptimize(first_contact(w, p, p + Eigen::Vector2d(0.005, 0.0), t, t + 0.01).hit);
    t += 0.01;
  }
}
BENCHMARK(BM_FirstContactStep);

void BM_ClearanceAt(benchmark::State& s) {
  const World w = world_of("random:3,size=8x8,obstacles=12,moving=3");
  double t = 0.0;
  for (auto _ : s) {
    benchmark::DoNotOptimize(clearance_at(w, {1.0 + std::fmod(0.5 * t, 6.0), 3.0}, t).distance_m);
    t += 0.01;
  }
}
BENCHMARK(BM_ClearanceAt);

// One 0.05 s step of every reactive walker, the robot crossing the room at 0.4 m/s on its
// start-goal line (episodes of 30 s, then the tracks start again).
void BM_AdvanceWalkers(benchmark::State& s, const char* spec) {
  World w = world_of(spec);
  const Eigen::Vector2d start(w.start.x_m, w.start.y_m);
  const Eigen::Vector2d dir = (w.goal_m - start).normalized();
  int k = 0;
  for (auto _ : s) {
    if (++k > 600) {
      reset_walkers(w);
      k = 1;
    }
    const double t = 0.05 * k;
    advance_walkers(w, t, {start + 0.4 * t * dir, 0.4 * dir, 0.2});
  }
}
BENCHMARK_CAPTURE(BM_AdvanceWalkers, random_2, "random:3,moving=2,walkers=reactive");
BENCHMARK_CAPTURE(BM_AdvanceWalkers, crowd_5, "crowd:1,walkers=reactive");
BENCHMARK_CAPTURE(BM_AdvanceWalkers, crowd_10, "crowd:1,n=10,walkers=reactive");

}  // namespace
}  // namespace parallax::sim

BENCHMARK_MAIN();
