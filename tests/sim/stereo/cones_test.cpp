// The dense matcher on real images (Middlebury 2003 "Cones"), against OpenCV's StereoBM
// and StereoSGBM measured in the same run (tools/perception_eval/cones_eval.hpp).
#include <gtest/gtest.h>

#include <cstdio>

#include "tools/perception_eval/cones_eval.hpp"

namespace parallax::eval {
namespace {

TEST(Cones, DenseMatcherVersusOpenCv) {
  const ConesResult r = evaluate_cones(PARALLAX_CONES_DIR);
  if (!r.ok && r.error.find("not found") != std::string::npos) GTEST_SKIP() << r.error;
  ASSERT_TRUE(r.ok) << r.error;
  std::printf(
      "Cones %dx%d, 64 disparities, one thread (density = valid/known, bad-2.0 on valid):\n",
      r.width_px, r.height_px);
  const auto row = [](const char* name, const MatcherScore& s) {
    std::printf("  %-24s density %5.1f %%  bad-2.0 %5.2f %%  %6.1f ms\n", name, 100 * s.density,
                100 * s.bad2, s.ms);
  };
  row("parallax census", r.ours);
  row("parallax, no left strip", r.ours_strip);
  row("OpenCV StereoBM (15)", r.bm);
  row("OpenCV StereoSGBM (5)", r.sgbm);
  EXPECT_EQ(r.ours_heap_allocs, 0U);
  // The requirement: within 2 points of SGBM's bad-2.0 at no lower density.
  EXPECT_LE(r.ours.bad2, r.sgbm.bad2 + 0.02);
  EXPECT_GE(r.ours.density, r.sgbm.density);
  // And absolute bounds that fail if the matcher regresses (measured 3.6 % / 84.5 %).
  EXPECT_LE(r.ours.bad2, 0.045);
  EXPECT_GE(r.ours.density, 0.82);
}

}  // namespace
}  // namespace parallax::eval
