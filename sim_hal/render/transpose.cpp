#include "sim_hal/render/transpose.hpp"

#include <algorithm>
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace parallax::sim {
namespace {

std::size_t at(int a, int b, int stride) {
  return static_cast<std::size_t>(a) * static_cast<std::size_t>(stride) +
         static_cast<std::size_t>(b);
}

// Scalar transpose of the sub-rectangle u in [u0, u1), v in [v0, v1), in cache blocks.
template <class T>
void scalar_block(const T* src, int width, int height, T* dst, int u0, int u1, int v0, int v1) {
  constexpr int kBlock = 32;
  for (int ub = u0; ub < u1; ub += kBlock) {
    for (int vb = v0; vb < v1; vb += kBlock) {
      for (int v = vb; v < std::min(v1, vb + kBlock); ++v) {
        for (int u = ub; u < std::min(u1, ub + kBlock); ++u) {
          dst[at(v, u, width)] = src[at(u, v, height)];
        }
      }
    }
  }
}

// Transposes `tile`×`tile` register blocks with Kernel, the ragged edges with scalars.
template <int kTile, class T, class Kernel>
void blocked(const T* src, int width, int height, T* dst, Kernel kernel) {
  const int w_full = width / kTile * kTile;
  const int h_full = height / kTile * kTile;
  for (int u = 0; u < w_full; u += kTile) {
    for (int v = 0; v < h_full; v += kTile)
      kernel(src + at(u, v, height), height, dst + at(v, u, width), width);
  }
  scalar_block(src, width, height, dst, w_full, width, 0, height);
  scalar_block(src, width, height, dst, 0, w_full, h_full, height);
}

#if defined(__SSE2__)
// In-register transposes: `in` points at a tile's first column (columns `in_stride` apart),
// `out` at its first row (rows `out_stride` apart).
void kernel_u8(const std::uint8_t* in, int in_stride, std::uint8_t* out, int out_stride) {
  __m128i r[16];
  for (int i = 0; i < 16; ++i) {
    r[i] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + at(i, 0, in_stride)));
  }
  // Four interleaving stages: bytes, halfwords, words, quadwords.
  __m128i t[16];
  for (int i = 0; i < 8; ++i) {
    t[i] = _mm_unpacklo_epi8(r[2 * i], r[2 * i + 1]);
    t[i + 8] = _mm_unpackhi_epi8(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm_unpacklo_epi16(t[2 * i], t[2 * i + 1]);
    r[i + 8] = _mm_unpackhi_epi16(t[2 * i], t[2 * i + 1]);
  }
  for (int i = 0; i < 8; ++i) {
    t[i] = _mm_unpacklo_epi32(r[2 * i], r[2 * i + 1]);
    t[i + 8] = _mm_unpackhi_epi32(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm_unpacklo_epi64(t[2 * i], t[2 * i + 1]);
    r[i + 8] = _mm_unpackhi_epi64(t[2 * i], t[2 * i + 1]);
  }
  // After the perfect shuffles output row j sits in register bitreverse4(j) order.
  static constexpr int kOrder[16] = {0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15};
  for (int j = 0; j < 16; ++j) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + at(j, 0, out_stride)), r[kOrder[j]]);
  }
}

void kernel_u16(const std::uint16_t* in, int in_stride, std::uint16_t* out, int out_stride) {
  __m128i r[8];
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + at(i, 0, in_stride)));
  }
  __m128i t[8];
  for (int i = 0; i < 4; ++i) {
    t[i] = _mm_unpacklo_epi16(r[2 * i], r[2 * i + 1]);
    t[i + 4] = _mm_unpackhi_epi16(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 4; ++i) {
    r[i] = _mm_unpacklo_epi32(t[2 * i], t[2 * i + 1]);
    r[i + 4] = _mm_unpackhi_epi32(t[2 * i], t[2 * i + 1]);
  }
  for (int i = 0; i < 4; ++i) {
    t[i] = _mm_unpacklo_epi64(r[2 * i], r[2 * i + 1]);
    t[i + 4] = _mm_unpackhi_epi64(r[2 * i], r[2 * i + 1]);
  }
  static constexpr int kOrder[8] = {0, 4, 2, 6, 1, 5, 3, 7};
  for (int j = 0; j < 8; ++j) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + at(j, 0, out_stride)), t[kOrder[j]]);
  }
}

void kernel_f32(const float* in, int in_stride, float* out, int out_stride) {
  __m128 a = _mm_loadu_ps(in);
  __m128 b = _mm_loadu_ps(in + at(1, 0, in_stride));
  __m128 c = _mm_loadu_ps(in + at(2, 0, in_stride));
  __m128 d = _mm_loadu_ps(in + at(3, 0, in_stride));
  _MM_TRANSPOSE4_PS(a, b, c, d);
  _mm_storeu_ps(out, a);
  _mm_storeu_ps(out + at(1, 0, out_stride), b);
  _mm_storeu_ps(out + at(2, 0, out_stride), c);
  _mm_storeu_ps(out + at(3, 0, out_stride), d);
}
#endif

}  // namespace

void transpose_to_rows(const std::uint8_t* src, int width, int height, std::uint8_t* dst) {
#if defined(__SSE2__)
  blocked<16>(src, width, height, dst, kernel_u8);
#else
  scalar_block(src, width, height, dst, 0, width, 0, height);
#endif
}

void transpose_to_rows(const std::uint16_t* src, int width, int height, std::uint16_t* dst) {
#if defined(__SSE2__)
  blocked<8>(src, width, height, dst, kernel_u16);
#else
  scalar_block(src, width, height, dst, 0, width, 0, height);
#endif
}

void transpose_to_rows(const float* src, int width, int height, float* dst) {
#if defined(__SSE2__)
  blocked<4>(src, width, height, dst, kernel_f32);
#else
  scalar_block(src, width, height, dst, 0, width, 0, height);
#endif
}

}  // namespace parallax::sim
