// AVX2 census and Hamming costs of the census matcher (census_x86.hpp says why the costs are
// the scalar matcher's). This file alone is compiled with -mavx2 and runs only after the
// matcher's __builtin_cpu_supports check: everything here except the entry points has
// internal linkage and it includes only plain-data headers and <immintrin.h>, so no
// AVX2-encoded copy of shared inline code (a std::min, a GreyView member) can leak into the
// rest of the program through the linker's choice between identical weak symbols.
//
// Census: per 32 pixels, 48 compares of 32 bytes, each shifted into its plane (acc · 2 −
// mask: the mask is 0xFF = −1 where the neighbour is darker; bytes are compared as signed
// after flipping their top bit, AVX2 has no unsigned byte compare). Costs: per pixel and 32
// candidates, six XOR and nibble-table popcounts (two PSHUFB) of 32 bytes and their sum.
#include "firmware/perception/stereo/census_x86.hpp"

#if defined(PARALLAX_STEREO_X86_CENSUS) && defined(__AVX2__)

#include <immintrin.h>

namespace parallax::perception::census_x86 {
namespace {

constexpr int kRadius = 3;
constexpr std::uint8_t kOutsideCost = 48;  // kCensusBits: a candidate beyond the image

int clampi(int v, int lo, int hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

int maxi(int a, int b) {
  return a > b ? a : b;
}

int mini(int a, int b) {
  return a < b ? a : b;
}

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

__m256i load32(const std::uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

__m128i load16(const std::uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

// One pixel with clamped columns, exactly census_matcher.cpp's census_row bit order.
void census_pixel(const CensusRows& rows, int x, bool reversed, std::uint8_t* planes,
                  std::size_t stride) {
  const int w = rows.width_px;
  const std::uint8_t c = rows.row[kRadius][x];
  std::uint64_t bits = 0;
  for (int dy = 0; dy <= 2 * kRadius; ++dy) {
    for (int dx = -kRadius; dx <= kRadius; ++dx) {
      if (dy == kRadius && dx == 0) continue;
      bits = (bits << 1U) | static_cast<std::uint64_t>(rows.row[dy][clampi(x + dx, 0, w - 1)] < c);
    }
  }
  const std::size_t i = reversed ? sz(w - 1 - x) : sz(x);
  for (int j = 0; j < kPlanes; ++j)
    planes[sz(j) * stride + i] = static_cast<std::uint8_t>(bits >> (40U - 8U * sz(j)));
}

// Pixels x .. x + 31, every neighbour inside the image.
void census32(const CensusRows& rows, int x, bool reversed, std::uint8_t* planes,
              std::size_t stride) {
  const __m256i flip = _mm256_set1_epi8(static_cast<char>(0x80));
  const __m256i c = _mm256_xor_si256(load32(rows.row[kRadius] + x), flip);
  __m256i acc[kPlanes];
  for (__m256i& a : acc)
    a = _mm256_setzero_si256();
  int n = 0;
#pragma GCC unroll 7
  for (int dy = 0; dy <= 2 * kRadius; ++dy) {
#pragma GCC unroll 7
    for (int dx = -kRadius; dx <= kRadius; ++dx) {
      if (dy == kRadius && dx == 0) continue;
      const __m256i nb = _mm256_xor_si256(load32(rows.row[dy] + x + dx), flip);
      const __m256i darker = _mm256_cmpgt_epi8(c, nb);
      __m256i& a = acc[n >> 3];
      a = _mm256_sub_epi8(_mm256_add_epi8(a, a), darker);
      ++n;
    }
  }
  const __m256i rev_in_lane =
      _mm256_setr_epi8(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 15, 14, 13, 12, 11, 10,
                       9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (int j = 0; j < kPlanes; ++j) {
    __m256i v = acc[j];
    std::size_t i = sz(x);
    if (reversed) {
      v = _mm256_permute4x64_epi64(_mm256_shuffle_epi8(v, rev_in_lane), 0x4E);
      i = sz(rows.width_px - 32 - x);
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(planes + sz(j) * stride + i), v);
  }
}

// Byte popcounts by a nibble table (AVX2 has no byte popcount).
__m256i popcount_bytes(__m256i v, __m256i table, __m256i low_nibbles) {
  const __m256i lo = _mm256_and_si256(v, low_nibbles);
  const __m256i hi = _mm256_and_si256(_mm256_srli_epi16(v, 4), low_nibbles);
  return _mm256_add_epi8(_mm256_shuffle_epi8(table, lo), _mm256_shuffle_epi8(table, hi));
}

__m128i popcount_bytes(__m128i v, __m128i table, __m128i low_nibbles) {
  const __m128i lo = _mm_and_si128(v, low_nibbles);
  const __m128i hi = _mm_and_si128(_mm_srli_epi16(v, 4), low_nibbles);
  return _mm_add_epi8(_mm_shuffle_epi8(table, lo), _mm_shuffle_epi8(table, hi));
}

}  // namespace

void census_planes_avx2(const CensusRows& rows, int xa, int xb, bool reversed, std::uint8_t* planes,
                        std::size_t stride) {
  const int w = rows.width_px;
  const int ia = maxi(xa, kRadius);  // vector columns: neighbours need no clamping
  const int ib = mini(xb, w - 1 - kRadius);
  if (ib - ia + 1 < 32) {
    for (int x = xa; x <= xb; ++x)
      census_pixel(rows, x, reversed, planes, stride);
    return;
  }
  for (int x = xa; x < ia; ++x)
    census_pixel(rows, x, reversed, planes, stride);
  int x = ia;
  for (; x + 31 <= ib; x += 32)
    census32(rows, x, reversed, planes, stride);
  if (x <= ib) census32(rows, ib - 31, reversed, planes, stride);  // overlaps, same bytes
  for (x = ib + 1; x <= xb; ++x)
    census_pixel(rows, x, reversed, planes, stride);
}

void pixel_costs_avx2(const std::uint8_t* left, const std::uint8_t* right_rev, std::size_t stride,
                      int width_px, int pa, int pb, int d, std::uint8_t* cost) {
  const __m256i table = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2,
                                         1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m256i low_nibbles = _mm256_set1_epi8(0x0F);
  const __m128i table16 = _mm256_castsi256_si128(table);
  const __m128i low16 = _mm256_castsi256_si128(low_nibbles);
  for (int x = pa; x <= pb; ++x) {
    __m256i l[kPlanes];
    for (int j = 0; j < kPlanes; ++j)
      l[j] = _mm256_set1_epi8(static_cast<char>(left[sz(j) * stride + sz(x)]));
    // Right pixel x − k is reversed entry (width − 1 − x) + k: ascending in k.
    const std::uint8_t* r = right_rev + sz(width_px - 1 - x);
    std::uint8_t* out = cost + sz(x) * sz(d);
    int k = 0;
    for (; d - k > 16; k += 32) {
      __m256i sum = popcount_bytes(_mm256_xor_si256(l[0], load32(r + k)), table, low_nibbles);
      for (int j = 1; j < kPlanes; ++j) {
        sum = _mm256_add_epi8(
            sum, popcount_bytes(_mm256_xor_si256(l[j], load32(r + sz(j) * stride + sz(k))), table,
                                low_nibbles));
      }
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + k), sum);
    }
    if (k < d) {  // at most 16 candidates left: half a vector
      __m128i sum = popcount_bytes(_mm_xor_si128(_mm256_castsi256_si128(l[0]), load16(r + k)),
                                   table16, low16);
      for (int j = 1; j < kPlanes; ++j) {
        sum = _mm_add_epi8(sum, popcount_bytes(_mm_xor_si128(_mm256_castsi256_si128(l[j]),
                                                             load16(r + sz(j) * stride + sz(k))),
                                               table16, low16));
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), sum);
    }
    for (int kk = x + 1; kk < d; ++kk)
      out[kk] = kOutsideCost;
  }
}

}  // namespace parallax::perception::census_x86

#endif  // PARALLAX_STEREO_X86_CENSUS && __AVX2__
