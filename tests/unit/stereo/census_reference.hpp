// The census definition the SIMD census tests compare with: 7×7 neighbourhood, rows and
// columns clamped at the image border, bit set where the neighbour is darker than the centre,
// neighbours in row-major order (census_matcher.cpp's census_row).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace parallax::perception::testing {

inline std::uint64_t census_at(const std::vector<std::uint8_t>& img, int w, int h, int y, int x) {
  auto at = [&](int yy, int xx) {
    yy = std::clamp(yy, 0, h - 1);
    xx = std::clamp(xx, 0, w - 1);
    return img[static_cast<std::size_t>(yy) * static_cast<std::size_t>(w) +
               static_cast<std::size_t>(xx)];
  };
  std::uint64_t bits = 0;
  for (int dy = -3; dy <= 3; ++dy) {
    for (int dx = -3; dx <= 3; ++dx) {
      if (dy == 0 && dx == 0) continue;
      bits = (bits << 1U) | static_cast<std::uint64_t>(at(y + dy, x + dx) < at(y, x));
    }
  }
  return bits;
}

}  // namespace parallax::perception::testing
