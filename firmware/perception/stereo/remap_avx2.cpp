// The rectifier's row remap with AVX2: eight output pixels per step, their four source
// pixels by two 32-bit gathers (v00 v01 from one row, v10 v11 from the next), the weights and
// the rounding of remap_pixel.hpp in 32-bit lanes, so the bytes are remap_pixel's. Eight
// pixels whose 2×2 source square (and the gathers' 4-byte reads) are not all inside the image
// go through remap_pixel itself (border replication). Only this file is built with -mavx2;
// the rectifier calls it after its __builtin_cpu_supports("avx2") check.
#include "firmware/perception/stereo/remap_pixel.hpp"

#if defined(__AVX2__)

#include <immintrin.h>

namespace parallax::perception::remap_detail {

void remap_row_avx2(const std::uint8_t* src, std::size_t stride, int w, int h,
                    const std::int16_t* xy, const std::uint16_t* frac, int cols,
                    std::uint8_t* out) {
  const __m256i stride_v = _mm256_set1_epi32(static_cast<int>(stride));
  // Inside: sx in [0, w − 4] (each gather reads 4 bytes from sx), sy in [0, h − 2].
  const __m256i sx_hi = _mm256_set1_epi32(w - 4);
  const __m256i sy_hi = _mm256_set1_epi32(h - 2);
  const __m256i zero = _mm256_setzero_si256();
  const __m256i byte = _mm256_set1_epi32(0xFF);
  const __m256i k32 = _mm256_set1_epi32(32);
  const __m256i round = _mm256_set1_epi32(1 << 14);
  const auto* row1 = reinterpret_cast<const int*>(src + stride);
  int x = 0;
  for (; x + 8 <= cols; x += 8) {
    const __m256i pairs = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(xy + 2 * x));
    const __m256i sx = _mm256_srai_epi32(_mm256_slli_epi32(pairs, 16), 16);
    const __m256i sy = _mm256_srai_epi32(pairs, 16);
    const __m256i outside = _mm256_or_si256(
        _mm256_or_si256(_mm256_cmpgt_epi32(sx, sx_hi), _mm256_cmpgt_epi32(zero, sx)),
        _mm256_or_si256(_mm256_cmpgt_epi32(sy, sy_hi), _mm256_cmpgt_epi32(zero, sy)));
    if (_mm256_testz_si256(outside, outside) == 0) {
      for (int i = 0; i < 8; ++i) {
        out[x + i] =
            remap_pixel(src, stride, w, h, xy[2 * (x + i)], xy[2 * (x + i) + 1], frac[x + i]);
      }
      continue;
    }
    const __m256i offset = _mm256_add_epi32(_mm256_mullo_epi32(sy, stride_v), sx);
    const __m256i g0 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(src), offset, 1);
    const __m256i g1 = _mm256_i32gather_epi32(row1, offset, 1);
    const __m256i f = _mm256_and_si256(
        _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(frac + x))),
        _mm256_set1_epi32(1023));
    const __m256i fx = _mm256_and_si256(f, _mm256_set1_epi32(31));
    const __m256i fy = _mm256_srli_epi32(f, 5);
    const __m256i gx = _mm256_sub_epi32(k32, fx);
    const __m256i gy = _mm256_sub_epi32(k32, fy);
    // Σ v·w = 32 · (v00·gx·gy + v01·fx·gy + v10·gx·fy + v11·fx·fy)
    const __m256i top =
        _mm256_add_epi32(_mm256_mullo_epi32(_mm256_and_si256(g0, byte), gx),
                         _mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(g0, 8), byte), fx));
    const __m256i bottom =
        _mm256_add_epi32(_mm256_mullo_epi32(_mm256_and_si256(g1, byte), gx),
                         _mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(g1, 8), byte), fx));
    const __m256i sum =
        _mm256_add_epi32(_mm256_mullo_epi32(top, gy), _mm256_mullo_epi32(bottom, fy));
    const __m256i v = _mm256_srli_epi32(_mm256_add_epi32(_mm256_slli_epi32(sum, 5), round), 15);
    // v <= 255 (the weights sum to 2^15), so the saturating packs are exact.
    const __m256i w16 = _mm256_packus_epi32(v, v);
    const __m256i w8 = _mm256_packus_epi16(w16, w16);
    const __m256i ordered =
        _mm256_permutevar8x32_epi32(w8, _mm256_setr_epi32(0, 4, 0, 0, 0, 0, 0, 0));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + x), _mm256_castsi256_si128(ordered));
  }
  for (; x < cols; ++x)
    out[x] = remap_pixel(src, stride, w, h, xy[2 * x], xy[2 * x + 1], frac[x]);
}

}  // namespace parallax::perception::remap_detail

#endif
