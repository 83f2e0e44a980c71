#include "sim_hal/render/texture_bank.hpp"

#include <algorithm>
#include <cmath>

#include "sim_hal/render/hash.hpp"

namespace parallax::sim {
namespace {

constexpr int kN = TextureBank::kSize;

// Periodic value noise: random lattice values every `period` texels, smoothly interpolated.
float value_noise(std::uint32_t seed, int x, int y, int period) {
  const int cells = kN / period;
  const int i = x / period;
  const int j = y / period;
  auto smooth = [](float t) { return t * t * (3.0f - 2.0f * t); };
  const float fx = smooth(static_cast<float>(x % period) / static_cast<float>(period));
  const float fy = smooth(static_cast<float>(y % period) / static_cast<float>(period));
  auto lattice = [&](int a, int b) {
    return 2.0f * unit_float(hash2(seed, a % cells, b % cells)) - 1.0f;
  };
  const float top = lattice(i, j) + fx * (lattice(i + 1, j) - lattice(i, j));
  const float bottom = lattice(i, j + 1) + fx * (lattice(i + 1, j + 1) - lattice(i, j + 1));
  return top + fy * (bottom - top);
}

}  // namespace

void TextureBank::generate(std::uint64_t seed) {
  if (ready() && seed_ == seed) return;
  seed_ = seed;
  std::size_t total = 0;
  for (int l = 0; l < kLevels; ++l) {
    offset_[static_cast<std::size_t>(l)] = total;
    total += static_cast<std::size_t>(kN >> l) * static_cast<std::size_t>(kN >> l);
  }
  data_.assign(total, 128);

  const auto s = static_cast<std::uint32_t>(mix64(seed) >> 32);
  std::vector<float> f(static_cast<std::size_t>(kN) * kN);
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int y = 0; y < kN; ++y) {
    for (int x = 0; x < kN; ++x) {
      const float white = 2.0f * unit_float(hash2(s, x, y)) - 1.0f;
      const float v = 0.55f * white + 0.45f * value_noise(s ^ 0x5bd1e995U, x, y, 8) +
                      0.35f * value_noise(s ^ 0x1b873593U, x, y, 32);
      f[static_cast<std::size_t>(y * kN + x)] = v;
      sum += v;
      sum_sq += static_cast<double>(v) * v;
    }
  }
  // Normalise to mean 128 and σ ≈ 40 grey levels, so ±3σ just fits in a byte.
  const double n = static_cast<double>(f.size());
  const double mean = sum / n;
  const double sd = std::sqrt(std::max(sum_sq / n - mean * mean, 1e-12));
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double g = 128.0 + 40.0 * (f[i] - mean) / sd;
    data_[i] = static_cast<std::uint8_t>(std::clamp(std::lround(g), 0L, 255L));
  }
  for (std::size_t i = 0; i < tiles_.size(); ++i) {
    tiles_[i] = 0.82f + 0.36f * unit_float(hash2(s ^ 0x7117e5U, static_cast<std::int32_t>(i), 0));
  }
  // Mip chain by 2×2 box filtering (rounded).
  for (int l = 1; l < kLevels; ++l) {
    const int side = kN >> l;
    const std::uint8_t* src = &data_[offset_[static_cast<std::size_t>(l - 1)]];
    std::uint8_t* dst = &data_[offset_[static_cast<std::size_t>(l)]];
    for (int y = 0; y < side; ++y) {
      for (int x = 0; x < side; ++x) {
        const int src_side = 2 * side;
        const int a = src[(2 * y) * src_side + 2 * x] + src[(2 * y) * src_side + 2 * x + 1] +
                      src[(2 * y + 1) * src_side + 2 * x] + src[(2 * y + 1) * src_side + 2 * x + 1];
        dst[y * side + x] = static_cast<std::uint8_t>((a + 2) / 4);
      }
    }
  }
}

}  // namespace parallax::sim
