// AVX-512 Hamming costs of the census matcher: census_x86_avx2.cpp's pixel_costs with the byte
// popcount of AVX512_BITALG (VPOPCNTB on 256/128-bit vectors, AVX512VL) instead of the nibble
// table: per 32 candidates and plane one XOR, one popcount and one add. Same planes, same
// sums, so the same bytes. This file alone is compiled with the AVX-512 flags and runs only
// after the matcher's __builtin_cpu_supports checks; it has no inline code shared with other
// files (see census_x86_avx2.cpp).
#include "firmware/perception/stereo/census_x86.hpp"

#if defined(PARALLAX_STEREO_X86_CENSUS) && defined(__AVX512BITALG__) && defined(__AVX512VL__)

#include <immintrin.h>

namespace parallax::perception::census_x86 {
namespace {

constexpr std::uint8_t kOutsideCost = 48;  // kCensusBits: a candidate beyond the image

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

__m256i load32(const std::uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

__m128i load16(const std::uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

}  // namespace

void pixel_costs_avx512bitalg(const std::uint8_t* left, const std::uint8_t* right_rev,
                              std::size_t stride, int width_px, int pa, int pb, int d,
                              std::uint8_t* cost) {
  for (int x = pa; x <= pb; ++x) {
    __m256i l[kPlanes];
    for (int j = 0; j < kPlanes; ++j)
      l[j] = _mm256_set1_epi8(static_cast<char>(left[sz(j) * stride + sz(x)]));
    // Right pixel x − k is reversed entry (width − 1 − x) + k: ascending in k.
    const std::uint8_t* r = right_rev + sz(width_px - 1 - x);
    std::uint8_t* out = cost + sz(x) * sz(d);
    int k = 0;
    for (; d - k > 16; k += 32) {
      __m256i sum = _mm256_popcnt_epi8(_mm256_xor_si256(l[0], load32(r + k)));
      for (int j = 1; j < kPlanes; ++j) {
        sum = _mm256_add_epi8(
            sum, _mm256_popcnt_epi8(_mm256_xor_si256(l[j], load32(r + sz(j) * stride + sz(k)))));
      }
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + k), sum);
    }
    if (k < d) {  // at most 16 candidates left: half a vector
      __m128i sum = _mm_popcnt_epi8(_mm_xor_si128(_mm256_castsi256_si128(l[0]), load16(r + k)));
      for (int j = 1; j < kPlanes; ++j) {
        sum = _mm_add_epi8(sum, _mm_popcnt_epi8(_mm_xor_si128(_mm256_castsi256_si128(l[j]),
                                                              load16(r + sz(j) * stride + sz(k)))));
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), sum);
    }
    for (int kk = x + 1; kk < d; ++kk)
      out[kk] = kOutsideCost;
  }
}

}  // namespace parallax::perception::census_x86

#endif
