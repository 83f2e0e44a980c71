// At pitch 0 the fast column caster and the per-pixel reference caster must render the
// same frame: same depth and ids, same boxes and visible fractions, nearly the same grey
// (they share the shading code; only rounding in how the hit point is reached differs).
#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/render/stereo_renderer.hpp"
#include "tests/sim/render/test_worlds.hpp"

namespace parallax::sim {
namespace {

RenderTarget render(const World& w, const Pose2d& pose, RenderPath path) {
  RenderOptions opt;
  opt.noise_sigma_grey = 0.0;
  opt.path = path;
  StereoRenderer r(StereoRig::from_config(config::StereoCamera{}), opt);
  RenderTarget t;
  r.render(w, pose, 0.0, 0, t);
  return t;
}

TEST(CasterAgreement, ColumnsMatchPixelsAtPitchZero) {
  const World w = test::busy_room();
  for (const Pose2d& pose : {Pose2d{0.5, 0.5, 0.785}, Pose2d{5.5, 5.5, -2.4}, Pose2d{3.0, 0.4, 1.6},
                             Pose2d{2.8, 2.2, 0.9}, Pose2d{1.8, 1.3, 2.5}}) {
    const RenderTarget c = render(w, pose, RenderPath::kColumns);
    const RenderTarget p = render(w, pose, RenderPath::kPixels);
    const std::size_t n = c.left.size();
    std::size_t id_diff = 0;
    std::size_t grey_far = 0;
    double grey_abs = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const float dc = c.depth_m[i];
      const float dp = p.depth_m[i];
      if (c.instance[i] != p.instance[i]) {
        ++id_diff;
        continue;  // a silhouette pixel decided the other way by rounding
      }
      if (std::isinf(dc) || std::isinf(dp)) {
        EXPECT_EQ(dc, dp) << i;
      } else if (std::abs(dc - dp) > 1e-5f * dc) {
        // Floor vs wall at the wall's foot can also flip by rounding; nothing else.
        EXPECT_EQ(c.instance[i], 0) << i;
        ++id_diff;
        continue;
      }
      const int dl = std::abs(int{c.left[i]} - int{p.left[i]});
      const int dr = std::abs(int{c.right[i]} - int{p.right[i]});
      grey_abs += dl + dr;
      grey_far += (dl > 3 ? 1 : 0) + (dr > 3 ? 1 : 0);
    }
    EXPECT_LT(id_diff, n / 2000) << "pose " << pose.x_m << "," << pose.y_m;
    EXPECT_LT(grey_abs / (2.0 * static_cast<double>(n)), 0.3);
    EXPECT_LT(grey_far, n / 200);
    ASSERT_EQ(c.obstacles.size(), p.obstacles.size());
    for (std::size_t k = 0; k < c.obstacles.size(); ++k) {
      const ObstacleTruth& a = c.obstacles[k];
      const ObstacleTruth& b = p.obstacles[k];
      EXPECT_EQ(a.id, b.id);
      EXPECT_NEAR(a.box.x_min, b.box.x_min, 1);
      EXPECT_NEAR(a.box.x_max, b.box.x_max, 1);
      EXPECT_NEAR(a.box.y_min, b.box.y_min, 1);
      EXPECT_NEAR(a.box.y_max, b.box.y_max, 1);
      EXPECT_NEAR(a.visible_fraction, b.visible_fraction, 0.01) << a.id;
      EXPECT_NEAR(a.unoccluded_px, b.unoccluded_px, 1 + b.unoccluded_px / 500) << a.id;
    }
  }
}

}  // namespace
}  // namespace parallax::sim
