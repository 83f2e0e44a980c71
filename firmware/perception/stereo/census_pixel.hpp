// Internal to the SIMD census paths (census_neon.cpp, census_x86_avx2.cpp): one pixel's census
// the scalar way, for the columns the vector loops do not cover, written into the six byte
// planes (census_neon.hpp's layout: plane j holds bits 47 − 8j .. 40 − 8j). always_inline and
// free of other code, so each SIMD file gets its own copy compiled with its own flags.
#pragma once

#include <cstddef>
#include <cstdint>

namespace parallax::perception::census_detail {

inline constexpr int kPixelRadius = 3;  // 7×7
inline constexpr int kPixelPlanes = 6;

// rows[dy]: image row y − 3 + dy (clamped by the caller); columns clamped at [0, w − 1];
// neighbours in census_matcher.cpp's census_row order; i = x, or w − 1 − x when reversed.
[[gnu::always_inline]] inline void census_pixel(const std::uint8_t* const* rows, int x, int w,
                                                bool reversed, std::uint8_t* planes,
                                                std::size_t stride) {
  auto col = [w](int c) { return c < 0 ? 0 : (c > w - 1 ? w - 1 : c); };
  const std::uint8_t centre = rows[kPixelRadius][x];
  std::uint64_t bits = 0;
  for (int dy = 0; dy <= 2 * kPixelRadius; ++dy) {
    for (int dx = -kPixelRadius; dx <= kPixelRadius; ++dx) {
      if (dy == kPixelRadius && dx == 0) continue;
      bits = (bits << 1U) | static_cast<std::uint64_t>(rows[dy][col(x + dx)] < centre);
    }
  }
  const auto i = static_cast<std::size_t>(reversed ? w - 1 - x : x);
  for (int j = 0; j < kPixelPlanes; ++j) {
    planes[static_cast<std::size_t>(j) * stride + i] =
        static_cast<std::uint8_t>(bits >> (40U - 8U * static_cast<unsigned>(j)));
  }
}

}  // namespace parallax::perception::census_detail
