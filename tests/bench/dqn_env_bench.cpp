// Environment throughput in analytic mode (the target: ≥ 100 000 steps/s on one core).
// A fixed pseudo-random action sequence drives the robot; episodes reset when done.
#include <benchmark/benchmark.h>

#include "sim_hal/world/make_world.hpp"
#include "tools/dqn/env.hpp"

namespace {

using parallax::dqn::EnvConfig;
using parallax::dqn::NavEnv;

void run(benchmark::State& st, const char* spec, bool noise) {
  auto lr = parallax::sim::make_world(spec);
  if (!lr.ok()) {
    st.SkipWithError(lr.error.c_str());
    return;
  }
  EnvConfig cfg;
  if (!noise) {
    cfg.obs.disparity_noise_px = 0.0;
    cfg.obs.dropout = 0.0;
  }
  NavEnv env(*lr.world, cfg, 1);
  env.reset();
  std::uint64_t x = 12345;
  std::int64_t episodes = 0;
  for (auto _ : st) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const auto r = env.step(static_cast<std::size_t>((x >> 33) % 5));
    benchmark::DoNotOptimize(r.state);
    if (r.done) {
      env.reset();
      ++episodes;
    }
  }
  st.SetItemsProcessed(st.iterations());
  st.counters["episodes"] = static_cast<double>(episodes);
}

void BM_EnvStep_Paper6x6(benchmark::State& st) {
  run(st, "paper6x6", true);
}
void BM_EnvStep_Paper6x6_NoNoise(benchmark::State& st) {
  run(st, "paper6x6", false);
}
void BM_EnvStep_Paper7x10(benchmark::State& st) {
  run(st, "paper7x10", true);
}
void BM_EnvStep_Random8(benchmark::State& st) {
  run(st, "random:7,size=6x6,obstacles=8", true);
}
BENCHMARK(BM_EnvStep_Paper6x6);
BENCHMARK(BM_EnvStep_Paper6x6_NoNoise);
BENCHMARK(BM_EnvStep_Paper7x10);
BENCHMARK(BM_EnvStep_Random8);

}  // namespace

BENCHMARK_MAIN();
