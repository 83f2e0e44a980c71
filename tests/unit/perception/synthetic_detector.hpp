// Random-weight detectors of the YOLOv8 family written in the real model file format:
// Conv-BN-SiLU blocks (BN folded: conv + bias + SiLU table), C2f (split, bottlenecks with
// residual add, concat), SPPF (three chained 5x5 max-pools + concat), PAN neck (nearest x2
// upsample + concat), decoupled DFL head on strides 8/16/32.
//
// Quantisation is post-training style: each conv's per-channel multiplier is calibrated on
// a synthetic image so the pre-activation int8 values use the range (some saturate), and
// SiLU goes through a 256-entry table, so every kernel sees realistic, varied data.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace parallax::perception::testing {

struct SyntheticDetectorConfig {
  int input_width = 64;
  int input_height = 64;
  std::array<int, 5> widths{8, 16, 24, 24, 32};   // channels at strides 2, 4, 8, 16, 32 (even)
  std::array<int, 4> backbone_depth{1, 1, 1, 1};  // bottlenecks of the C2f at strides 4..32
  int neck_depth = 1;
  int reg_max = 16;
  int classes = 3;
  std::uint64_t seed = 1;
};

std::vector<std::uint8_t> build_synthetic_detector(const SyntheticDetectorConfig& config);

// A deterministic grey image: gradient, a few flat blocks and noise.
std::vector<std::uint8_t> synthetic_image(int width, int height, std::uint64_t seed);

}  // namespace parallax::perception::testing
