// The dense stereo matcher on real images — Middlebury 2003 "Cones" (quarter size,
// ground truth disparity × 4 in disp_left.png, 0 = unknown) — scored the same way as
// OpenCV's StereoBM and StereoSGBM run in the same process, one thread, 64 disparities.
// density = valid pixels / pixels with known truth; bad-2.0 = share of valid pixels off by
// more than 2 px. OpenCV calib3d is used here (host tool) and never in the firmware.
#pragma once

#include <cstdint>
#include <string>

namespace parallax::eval {

struct MatcherScore {
  double density = 0.0;
  double bad2 = 0.0;
  double ms = 0.0;  // best of several runs
};

struct ConesResult {
  bool ok = false;
  std::string error;
  int width_px = 0;
  int height_px = 0;
  MatcherScore ours;                   // census matcher, full search
  MatcherScore ours_strip;             // without results in the left 63 columns, as OpenCV
  MatcherScore bm;                     // StereoBM, block 15
  MatcherScore sgbm;                   // StereoSGBM, block 5, P1 8·25, P2 32·25
  std::uint64_t ours_heap_allocs = 0;  // during our matches (must be 0)
};

ConesResult evaluate_cones(const std::string& dir, int runs = 5);

}  // namespace parallax::eval
