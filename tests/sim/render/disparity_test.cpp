// The two views agree with the depth truth: for textured patches of the left image, block
// matching along the row finds them in the right image at disparity f·T/Z (within 0.5 px).
// A wrong baseline, a right eye on the wrong side, or depth that is not the optical-axis
// Z would all break it; the control below checks that the test does notice a 15 % error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim {
namespace {

constexpr int kHalfW = 7;
constexpr int kHalfH = 3;
constexpr int kMaxDisparity = 48;

// Sum of absolute differences between the left window at (u, v) and the right one at u − d.
long sad(const RenderTarget& t, int u, int v, int d) {
  long s = 0;
  for (int dv = -kHalfH; dv <= kHalfH; ++dv) {
    for (int du = -kHalfW; du <= kHalfW; ++du) {
      s += std::abs(static_cast<int>(t.left[t.index(u + du, v + dv)]) -
                    static_cast<int>(t.right[t.index(u + du - d, v + dv)]));
    }
  }
  return s;
}

// Best disparity with sub-pixel parabola refinement; NaN when ambiguous.
double match(const RenderTarget& t, int u, int v) {
  std::vector<long> cost;
  const int d_max = std::min(kMaxDisparity, u - kHalfW - 1);
  for (int d = 0; d <= d_max; ++d)
    cost.push_back(sad(t, u, v, d));
  const auto best = std::min_element(cost.begin(), cost.end()) - cost.begin();
  if (best == 0 || best == static_cast<long>(cost.size()) - 1) return std::nan("");
  const auto c0 = static_cast<double>(cost[static_cast<std::size_t>(best - 1)]);
  const auto c1 = static_cast<double>(cost[static_cast<std::size_t>(best)]);
  const auto c2 = static_cast<double>(cost[static_cast<std::size_t>(best + 1)]);
  const double denom = c0 - 2 * c1 + c2;
  return static_cast<double>(best) + (denom > 0 ? 0.5 * (c0 - c2) / denom : 0.0);
}

struct Sample {
  double predicted_px;  // f·T/Z from the depth truth
  double matched_px;
};

// True if left pixel (u, v), at disparity d, is hidden in the right view: some pixel to
// its right in the same row is nearer and lands on (or over) the same right-image spot.
bool occluded_in_right(const RenderTarget& t, const StereoRig& rig, int u, int v, double d) {
  for (int x = u + 1; x < t.width_px && x - u <= kMaxDisparity + 2; ++x) {
    const double dx = rig.fx_px * rig.baseline_m / t.depth_m[t.index(x, v)];
    if (dx > d && x - dx <= u - d + 1.0) return true;
  }
  return false;
}

// Patches on one surface whose disparity is nearly constant (|Δd| < 0.4 px over the
// window) and that the right eye sees too, so a block matcher's answer is well defined.
std::vector<Sample> samples(const RenderTarget& t, const StereoRig& rig, double baseline_m) {
  std::vector<Sample> out;
  for (int v = 10; v < t.height_px - 10; v += 5) {
    for (int u = 40; u < t.width_px - 10; u += 5) {
      const float z = t.depth_m[t.index(u, v)];
      if (!std::isfinite(z)) continue;
      const std::uint16_t id = t.instance[t.index(u, v)];
      float z_min = z;
      float z_max = z;
      bool same = true;
      for (int dv = -kHalfH; dv <= kHalfH && same; ++dv) {
        for (int du = -kHalfW; du <= kHalfW; ++du) {
          const float zz = t.depth_m[t.index(u + du, v + dv)];
          same = same && t.instance[t.index(u + du, v + dv)] == id && std::isfinite(zz);
          z_min = std::min(z_min, zz);
          z_max = std::max(z_max, zz);
        }
      }
      const double d_near = rig.fx_px * baseline_m / z_min;
      const double d_far = rig.fx_px * baseline_m / z_max;
      if (!same || d_near - d_far > 0.4) continue;
      const double predicted = rig.fx_px * baseline_m / z;
      if (predicted > kMaxDisparity - 2 || u - predicted - kHalfW < 2) continue;
      bool hidden = false;
      for (int dv = -kHalfH; dv <= kHalfH && !hidden; ++dv) {
        for (int du = -kHalfW; du <= kHalfW && !hidden; ++du) {
          hidden =
              occluded_in_right(t, rig, u + du, v + dv,
                                rig.fx_px * rig.baseline_m / t.depth_m[t.index(u + du, v + dv)]);
        }
      }
      if (hidden) continue;
      const double m = match(t, u, v);
      if (std::isnan(m)) continue;
      out.push_back({predicted, m});
    }
  }
  return out;
}

World stereo_scene() {
  World w = test::empty_room(8.0, 6.0, 1.5, 11);
  w.obstacles.push_back(test::crate(1, 2.6, 3.3, 0.0, 0.25, 0.5, 0.8));
  w.obstacles.push_back(test::pillar(2, 3.6, 1.9, 0.25, 1.5));
  w.obstacles.push_back(test::person(3, 4.8, 4.3, 3.1, {170, 60, 50}, {50, 60, 90}));
  return w;
}

RenderTarget render_scene(const StereoRig& rig) {
  RenderOptions opt;
  opt.noise_sigma_grey = 0.0;
  StereoRenderer r(rig, opt);
  RenderTarget t;
  const World w = stereo_scene();
  r.render(w, {0.4, 3.0, 0.0}, 0.0, 0, t);
  return t;
}

double fraction_within(const std::vector<Sample>& s, double tol_px) {
  const auto n = std::count_if(s.begin(), s.end(), [&](const Sample& x) {
    return std::abs(x.matched_px - x.predicted_px) < tol_px;
  });
  return static_cast<double>(n) / static_cast<double>(s.size());
}

class Disparity : public ::testing::TestWithParam<double> {};

TEST_P(Disparity, MatchedDisparityIsFocalTimesBaselineOverDepth) {
  StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  rig.mount_pitch_rad = GetParam();
  const RenderTarget t = render_scene(rig);
  const std::vector<Sample> s = samples(t, rig, rig.baseline_m);
  ASSERT_GT(s.size(), 300U);
  std::vector<double> err;
  for (const Sample& x : s)
    err.push_back(std::abs(x.matched_px - x.predicted_px));
  std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
  std::printf("%zu patches: median |error| %.3f px, %.1f %% within 0.5 px\n", s.size(),
              err[err.size() / 2], 100.0 * fraction_within(s, 0.5));
  EXPECT_LT(err[err.size() / 2], 0.15) << "median |error| in px";
  EXPECT_GT(fraction_within(s, 0.5), 0.97);
  // Disparities from about 3 px (far wall) to over 10 px (the crate) are all covered.
  const auto [lo, hi] = std::minmax_element(
      s.begin(), s.end(),
      [](const Sample& a, const Sample& b) { return a.predicted_px < b.predicted_px; });
  EXPECT_LT(lo->predicted_px, 5.0);
  EXPECT_GT(hi->predicted_px, 10.0);
}

TEST_P(Disparity, TheCheckNoticesAFifteenPercentBaselineError) {
  StereoRig rig = StereoRig::from_config(config::StereoCamera{});
  rig.mount_pitch_rad = GetParam();
  const RenderTarget t = render_scene(rig);
  EXPECT_LT(fraction_within(samples(t, rig, 1.15 * rig.baseline_m), 0.5), 0.5);
}

INSTANTIATE_TEST_SUITE_P(Pitches, Disparity, ::testing::Values(0.0, 0.2));

}  // namespace
}  // namespace parallax::sim
