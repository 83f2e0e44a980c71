// Seeded Gaussian sensor noise, cheap enough for every pixel of every frame.
//
// A table of i.i.d. N(0, σ²) samples is made once; each image line (a column for the
// column caster, a row for the pixel caster) adds a window of it that starts at a random
// offset, drawn from a stream seeded by (world seed, frame index, eye). Samples within a
// line are independent; two lines share samples only if their windows happen to overlap
// (for 240-pixel columns, 0.7 % of pairs overlap partly). One load per pixel instead of a
// random draw and a transform, which is most of what noise would otherwise cost. The same
// inputs give the same bytes; a new frame or seed gives new noise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim_hal/render/stereo_rig.hpp"

namespace parallax::sim {

class SensorNoise {
 public:
  static constexpr std::size_t kTableSize = std::size_t{1} << 16;
  static constexpr std::size_t kMaxLine = 4096;  // longest line (pixels) line() serves

  explicit SensorNoise(double sigma_grey = 0.0);

  [[nodiscard]] double sigma_grey() const { return sigma_; }
  [[nodiscard]] bool enabled() const { return sigma_ > 0.0; }

  void start(std::uint64_t world_seed, std::uint64_t frame_index, Eye eye);

  // Noise for the next line of up to kMaxLine pixels.
  const float* line() {
    // xorshift64*: cheap and plenty good for picking offsets.
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    const std::uint64_t r = state_ * 0x2545f4914f6cdd1dULL;
    return table_.data() + ((r >> 32) & (kTableSize - 1));
  }

 private:
  std::vector<float> table_;  // kTableSize samples + kMaxLine repeated, so no window wraps
  double sigma_ = 0.0;
  std::uint64_t state_ = 1;
};

}  // namespace parallax::sim
