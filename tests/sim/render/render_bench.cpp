// Renderer speed: one 320×240 stereo pair with ground truth in the busy 6×6 m room
// (8 obstacles, 60 parts). Budget: 2 ms on one core in Release at pitch 0.
#include <benchmark/benchmark.h>

#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim {
namespace {

void run(benchmark::State& state, double pitch_rad, double noise_sigma) {
  const World w = test::busy_room();
  StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  rig.mount_pitch_rad = pitch_rad;
  RenderOptions opt;
  opt.noise_sigma_grey = noise_sigma;
  StereoRenderer r(rig, opt);
  RenderTarget t;
  r.render(w, w.start, 0.0, 0, t);  // first frame sizes everything
  std::uint64_t frame = 1;
  for (auto _ : state) {
    // Turn a little every frame so the view (and the work) is not one fixed image.
    Pose2d pose = w.start;
    pose.yaw_rad += 0.3 * static_cast<double>(frame % 8) / 8.0;
    r.render(w, pose, 0.1 * static_cast<double>(frame), frame, t);
    benchmark::DoNotOptimize(t.left.data());
    benchmark::DoNotOptimize(t.right.data());
    ++frame;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_StereoPairWithTruth(benchmark::State& state) {
  run(state, 0.0, 2.0);
}
// The same pair from poses all over the room (near obstacles, into corners, among
// persons), one benchmark per pose: the slowest view is what has to fit the budget.
void BM_StereoPairWithTruthAtPose(benchmark::State& state) {
  const World w = test::busy_room();
  StereoRenderer r(StereoRig::from_config(config::StereoCamera{}));
  RenderTarget t;
  const Pose2d poses[] = {{0.5, 0.5, 0.785}, {5.5, 5.5, -2.4}, {3.0, 0.4, 1.6}, {0.4, 3.0, -0.3},
                          {2.8, 2.2, 0.9},   {1.8, 1.3, 2.5},  {5.0, 1.0, 2.0}, {3.2, 5.6, -1.2}};
  const Pose2d pose = poses[state.range(0)];
  r.render(w, pose, 0.0, 0, t);
  std::uint64_t frame = 1;
  for (auto _ : state) {
    r.render(w, pose, 0.0, frame, t);
    benchmark::DoNotOptimize(t.left.data());
    ++frame;
  }
}
void BM_StereoPairNoiseless(benchmark::State& state) {
  run(state, 0.0, 0.0);
}
void BM_StereoPairPitched(benchmark::State& state) {
  run(state, 0.2, 2.0);
}

BENCHMARK(BM_StereoPairWithTruth)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_StereoPairWithTruthAtPose)->DenseRange(0, 7)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoPairNoiseless)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_StereoPairPitched)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
}  // namespace parallax::sim

BENCHMARK_MAIN();
