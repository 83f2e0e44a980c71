// Same inputs, same bytes; the seed and the frame index change the noise (and the seed the
// textures); the noise has the σ asked for; nothing allocates once the first frame is done.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include "firmware/core/heap_monitor.hpp"
#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim {
namespace {

RenderTarget render(const World& w, double sigma, std::uint64_t frame) {
  RenderOptions opt;
  opt.noise_sigma_grey = sigma;
  StereoRenderer r(StereoRig::from_config(config::StereoCamera{}), opt);
  RenderTarget t;
  r.render(w, w.start, 0.0, frame, t);
  return t;
}

// Noisy minus clean, over pixels not clipped at 0 or 255.
std::vector<int> residual(const std::vector<std::uint8_t>& noisy,
                          const std::vector<std::uint8_t>& clean) {
  std::vector<int> r;
  for (std::size_t i = 0; i < noisy.size(); ++i) {
    if (clean[i] > 10 && clean[i] < 245) r.push_back(int{noisy[i]} - int{clean[i]});
  }
  return r;
}

double fraction_equal(const std::vector<int>& a, const std::vector<int>& b) {
  std::size_t same = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    same += a[i] == b[i] ? 1 : 0;
  return static_cast<double>(same) / static_cast<double>(a.size());
}

TEST(Determinism, SameInputsGiveIdenticalBytes) {
  const World w = test::busy_room(5);
  const RenderTarget a = render(w, 2.0, 17);
  const RenderTarget b = render(w, 2.0, 17);
  EXPECT_EQ(a.left, b.left);
  EXPECT_EQ(a.right, b.right);
  EXPECT_EQ(a.instance, b.instance);
  EXPECT_EQ(0, std::memcmp(a.depth_m.data(), b.depth_m.data(), a.depth_m.size() * sizeof(float)));
}

TEST(Determinism, SeedAndFrameChangeTheNoise) {
  World w = test::busy_room(5);
  const RenderTarget clean = render(w, 0.0, 0);
  const std::vector<int> r_a = residual(render(w, 2.0, 0).left, clean.left);
  const std::vector<int> r_frame = residual(render(w, 2.0, 1).left, clean.left);
  World w2 = w;
  w2.seed = 6;
  const RenderTarget clean2 = render(w2, 0.0, 0);
  const std::vector<int> r_seed = residual(render(w2, 2.0, 0).left, clean2.left);
  ASSERT_EQ(r_a.size(), r_frame.size());
  // Independent N(0, 2²) samples rounded to integers agree about 20 % of the time.
  EXPECT_LT(fraction_equal(r_a, r_frame), 0.3);
  EXPECT_LT(fraction_equal(r_a, r_seed), 0.3);
  // The clean images do not depend on the frame, only on the seed (textures, light).
  EXPECT_EQ(clean.left, render(w, 0.0, 9).left);
  EXPECT_NE(clean.left, clean2.left);
}

TEST(Determinism, NoiseIsZeroMeanWithTheRequestedSigma) {
  const World w = test::busy_room(5);
  const RenderTarget clean = render(w, 0.0, 0);
  const RenderTarget noisy = render(w, 3.0, 4);
  for (const auto& [n, c] : {std::pair{&noisy.left, &clean.left}, {&noisy.right, &clean.right}}) {
    const std::vector<int> r = residual(*n, *c);
    const double mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(r.size());
    double var = 0.0;
    for (int x : r)
      var += (x - mean) * (x - mean);
    const double sd = std::sqrt(var / static_cast<double>(r.size()));
    EXPECT_NEAR(mean, 0.0, 0.05);
    // Rounding adds 1/12 grey² of variance.
    EXPECT_NEAR(sd, std::sqrt(9.0 + 1.0 / 12.0), 0.1);
  }
  // The eyes' noise is independent.
  const std::vector<int> rl = residual(noisy.left, clean.left);
  const std::vector<int> rr = residual(noisy.right, clean.right);
  EXPECT_LT(fraction_equal(rl, rr), 0.2);
}

TEST(Determinism, LightLevelScalesBrightness) {
  World w = test::busy_room(5);
  const RenderTarget full = render(w, 0.0, 0);
  w.light_level = 0.5;
  const RenderTarget half = render(w, 0.0, 0);
  const double a = std::accumulate(full.left.begin(), full.left.end(), 0.0);
  const double b = std::accumulate(half.left.begin(), half.left.end(), 0.0);
  EXPECT_NEAR(b / a, 0.5, 0.03);
}

TEST(Determinism, NothingAllocatesAfterTheFirstFrame) {
  ASSERT_TRUE(core::heap_monitor_active());
  const World w = test::busy_room(5);
  for (const double pitch : {0.0, 0.2}) {
    StereoRig rig = StereoRig::from_config(config::StereoCamera{});
    rig.mount_pitch_rad = pitch;
    StereoRenderer r(rig);
    RenderTarget t;
    r.render(w, w.start, 0.0, 0, t);
    core::HeapRegion region;
    for (std::uint64_t f = 1; f < 4; ++f)
      r.render(w, {1.0, 1.0, 0.3 * static_cast<double>(f)}, 0.1 * static_cast<double>(f), f, t);
    EXPECT_EQ(region.allocations(), 0U) << "pitch " << pitch;
  }
}

TEST(Determinism, TargetIsSizedToTheRig) {
  StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  rig.width_px = 160;
  rig.height_px = 96;
  rig.cx_px = 79.5;
  rig.cy_px = 47.5;
  rig.fx_px = rig.fy_px = 114.0;
  StereoRenderer r(rig);
  RenderTarget t;
  t.resize(320, 240);
  const World w = test::demo_room();
  r.render(w, w.start, 0.0, 0, t);
  EXPECT_EQ(t.width_px, 160);
  EXPECT_EQ(t.height_px, 96);
  EXPECT_EQ(t.left.size(), 160U * 96U);
  EXPECT_FALSE(t.obstacles.empty());
}

}  // namespace
}  // namespace parallax::sim
