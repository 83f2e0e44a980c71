// Environment throughput in analytic mode (the target: ≥ 100 000 steps/s on one core).
// A fixed pseudo-random action sequence drives the robot; episodes reset when done.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "sim_hal/world/make_world.hpp"
#include "tools/dqn/env.hpp"
#include "tools/dqn/observation.hpp"

namespace {

using parallax::dqn::EnvConfig;
using parallax::dqn::NavEnv;

void run(benchmark::State& st, const char* spec, bool noise, bool band = false) {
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
  cfg.obs.band_readings = band;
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
void BM_EnvStep_Paper6x6_Band(benchmark::State& st) {
  run(st, "paper6x6", true, true);
}

// One AnalyticObservation::observe() from random free poses, without and with the emulated
// band (AnalyticObsConfig::band_readings): the band's own cost per frame.
void observe(benchmark::State& st, const char* spec, bool band, double noise_px = 0.25) {
  auto lr = parallax::sim::make_world(spec);
  if (!lr.ok()) {
    st.SkipWithError(lr.error.c_str());
    return;
  }
  const parallax::sim::World& w = *lr.world;
  parallax::dqn::AnalyticObsConfig oc;
  oc.band_readings = band;
  oc.disparity_noise_px = noise_px;
  parallax::dqn::AnalyticObservation obs(parallax::config::kDefaultRobot, {}, oc, false);
  obs.reset(w, 1);
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> ux(0.3, w.size_x_m - 0.3);
  std::uniform_real_distribution<double> uy(0.3, w.size_y_m - 0.3);
  std::uniform_real_distribution<double> yaw(-3.14159, 3.14159);
  std::vector<parallax::sim::Pose2d> poses(1024);
  for (auto& p : poses)
    p = {ux(g), uy(g), yaw(g)};
  std::size_t i = 0;
  for (auto _ : st) {
    const auto d = obs.observe(w, poses[i++ & 1023U], 0.0);
    benchmark::DoNotOptimize(d);
    benchmark::DoNotOptimize(obs.readings().band_count);
  }
  st.SetItemsProcessed(st.iterations());
}
void BM_Observe_Paper6x6(benchmark::State& st) {
  observe(st, "paper6x6", false);
}
void BM_Observe_Paper6x6_Band(benchmark::State& st) {
  observe(st, "paper6x6", true);
}
void BM_Observe_Random8(benchmark::State& st) {
  observe(st, "random:7,size=6x6,obstacles=8", false);
}
void BM_Observe_Paper6x6_BandNoNoise(benchmark::State& st) {
  observe(st, "paper6x6", true, 0.0);
}
void BM_Observe_Random8_Band(benchmark::State& st) {
  observe(st, "random:7,size=6x6,obstacles=8", true);
}
BENCHMARK(BM_EnvStep_Paper6x6);
BENCHMARK(BM_EnvStep_Paper6x6_NoNoise);
BENCHMARK(BM_EnvStep_Paper7x10);
BENCHMARK(BM_EnvStep_Random8);
BENCHMARK(BM_EnvStep_Paper6x6_Band);
BENCHMARK(BM_Observe_Paper6x6);
BENCHMARK(BM_Observe_Paper6x6_Band);
BENCHMARK(BM_Observe_Paper6x6_BandNoNoise);
BENCHMARK(BM_Observe_Random8);
BENCHMARK(BM_Observe_Random8_Band);

}  // namespace

BENCHMARK_MAIN();
