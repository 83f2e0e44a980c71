// Internal to the rectifier: one output pixel of the fixed-point bilinear remap (cv::remap
// INTER_LINEAR for 8-bit images with CV_16SC2 + CV_16UC1 maps and BORDER_REPLICATE: the
// fraction index f = fy·32 + fx, weights (32−fx)(32−fy)·32 etc., exact in 15 bits, result
// (Σ v·w + 2^14) >> 15). always_inline, so that the AVX2 file (remap_avx2.cpp, built with
// -mavx2) and the portable loop share it without an AVX2-encoded copy leaking.
#pragma once

#include <cstddef>
#include <cstdint>

namespace parallax::perception::remap_detail {

// The image rows start at src + y · stride; (sx, sy) the map's integer source position, frac
// its fraction index.
[[gnu::always_inline]] inline std::uint8_t remap_pixel(const std::uint8_t* src, std::size_t stride,
                                                       int w, int h, int sx, int sy,
                                                       std::uint16_t frac) {
  const int f = frac & 1023;
  const int fx = f & 31;
  const int fy = f >> 5;
  const int w00 = (32 - fx) * (32 - fy) * 32;
  const int w01 = fx * (32 - fy) * 32;
  const int w10 = (32 - fx) * fy * 32;
  const int w11 = fx * fy * 32;
  int v00 = 0;
  int v01 = 0;
  int v10 = 0;
  int v11 = 0;
  if (sx >= 0 && sy >= 0 && sx < w - 1 && sy < h - 1) {  // the common case: no clamping
    const std::uint8_t* r0 = src + static_cast<std::size_t>(sy) * stride + sx;
    v00 = r0[0];
    v01 = r0[1];
    v10 = r0[stride];
    v11 = r0[stride + 1];
  } else {
    auto cl = [](int v, int hi) { return v < 0 ? 0 : (v > hi ? hi : v); };
    const int x0 = cl(sx, w - 1);
    const int x1 = cl(sx + 1, w - 1);
    const std::uint8_t* r0 = src + static_cast<std::size_t>(cl(sy, h - 1)) * stride;
    const std::uint8_t* r1 = src + static_cast<std::size_t>(cl(sy + 1, h - 1)) * stride;
    v00 = r0[x0];
    v01 = r0[x1];
    v10 = r1[x0];
    v11 = r1[x1];
  }
  const int acc = v00 * w00 + v01 * w01 + v10 * w10 + v11 * w11 + (1 << 14);
  const int v = acc >> 15;
  return static_cast<std::uint8_t>(v > 255 ? 255 : v);
}

// One output row of cols pixels with AVX2, eight at a time (remap_avx2.cpp): the same bytes
// as remap_pixel. Only on a CPU with AVX2.
void remap_row_avx2(const std::uint8_t* src, std::size_t stride, int w, int h,
                    const std::int16_t* xy, const std::uint16_t* frac, int cols, std::uint8_t* out);

}  // namespace parallax::perception::remap_detail
