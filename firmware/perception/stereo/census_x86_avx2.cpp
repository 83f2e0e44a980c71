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

#include <cstring>

#include "firmware/perception/stereo/census_pixel.hpp"
#include "firmware/perception/stereo/stereo_types.hpp"

namespace parallax::perception::census_x86 {
namespace {

constexpr int kRadius = 3;
constexpr std::uint8_t kOutsideCost = 48;  // kCensusBits: a candidate beyond the image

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

// One pixel with clamped columns (census_pixel.hpp).
void census_pixel(const CensusRows& rows, int x, bool reversed, std::uint8_t* planes,
                  std::size_t stride) {
  census_detail::census_pixel(rows.row, x, rows.width_px, reversed, planes, stride);
}

// Pixels x .. x + 31 of an image w wide, read from src[dy] + sx .. (sx = x for the image's
// own rows; a border block reads rows with replicated border columns instead).
void census32(const std::uint8_t* const* src, int sx, int x, int w, bool reversed,
              std::uint8_t* planes, std::size_t stride) {
  const __m256i flip = _mm256_set1_epi8(static_cast<char>(0x80));
  const __m256i c = _mm256_xor_si256(load32(src[kRadius] + sx), flip);
  __m256i acc[kPlanes];
  for (__m256i& a : acc)
    a = _mm256_setzero_si256();
  int n = 0;
#pragma GCC unroll 7
  for (int dy = 0; dy <= 2 * kRadius; ++dy) {
#pragma GCC unroll 7
    for (int dx = -kRadius; dx <= kRadius; ++dx) {
      if (dy == kRadius && dx == 0) continue;
      const __m256i nb = _mm256_xor_si256(load32(src[dy] + sx + dx), flip);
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
      i = sz(w - 32 - x);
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

template <int R>
void window_sums_r(const std::uint8_t* pcost, int xa, int xb, int d, std::uint16_t* h,
                   std::uint16_t* v) {
  const std::size_t du = sz(d);
  const std::size_t end = sz(xb + 1) * du;
  std::size_t i = sz(xa) * du;
  const std::uint8_t* p = pcost - sz(R) * du;  // column x − R
  // 32 entries at a time, the first up to five terms added as bytes (pixel costs are at
  // most 48, 5 · 48 < 256), the rest after widening.
  constexpr int kByteTerms = 2 * R + 1 < 5 ? 2 * R + 1 : 5;
  for (; i + 32 <= end; i += 32) {
    __m256i bytes = load32(p + i);
#pragma GCC unroll 4
    for (int o = 1; o < kByteTerms; ++o)
      bytes = _mm256_add_epi8(bytes, load32(p + i + sz(o) * du));
    __m256i sum[2] = {_mm256_cvtepu8_epi16(_mm256_castsi256_si128(bytes)),
                      _mm256_cvtepu8_epi16(_mm256_extracti128_si256(bytes, 1))};
#pragma GCC unroll 6
    for (int o = kByteTerms; o <= 2 * R; ++o) {
      sum[0] = _mm256_add_epi16(sum[0], _mm256_cvtepu8_epi16(load16(p + i + sz(o) * du)));
      sum[1] = _mm256_add_epi16(sum[1], _mm256_cvtepu8_epi16(load16(p + i + sz(o) * du + 16)));
    }
    for (int half = 0; half < 2; ++half) {
      auto* hp = reinterpret_cast<__m256i*>(h + i + sz(16 * half));
      auto* vp = reinterpret_cast<__m256i*>(v + i + sz(16 * half));
      const __m256i old = _mm256_loadu_si256(hp);
      _mm256_storeu_si256(
          vp, _mm256_add_epi16(_mm256_loadu_si256(vp), _mm256_sub_epi16(sum[half], old)));
      _mm256_storeu_si256(hp, sum[half]);
    }
  }
  for (; i + 16 <= end; i += 16) {
    __m256i sum = _mm256_cvtepu8_epi16(load16(p + i));
#pragma GCC unroll 10
    for (int o = 1; o <= 2 * R; ++o)
      sum = _mm256_add_epi16(sum, _mm256_cvtepu8_epi16(load16(p + i + sz(o) * du)));
    auto* hp = reinterpret_cast<__m256i*>(h + i);
    auto* vp = reinterpret_cast<__m256i*>(v + i);
    const __m256i old = _mm256_loadu_si256(hp);
    _mm256_storeu_si256(vp, _mm256_add_epi16(_mm256_loadu_si256(vp), _mm256_sub_epi16(sum, old)));
    _mm256_storeu_si256(hp, sum);
  }
  for (; i < end; ++i) {
    unsigned sum = 0;
    for (int o = 0; o <= 2 * R; ++o)
      sum += p[i + sz(o) * du];
    v[i] = static_cast<std::uint16_t>(v[i] + sum - h[i]);
    h[i] = static_cast<std::uint16_t>(sum);
  }
}

// Horizontal minimum of eight unsigned words.
std::uint32_t hmin_u32(__m256i v) {
  __m128i m = _mm_min_epu32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  m = _mm_min_epu32(m, _mm_shuffle_epi32(m, 0x4E));
  m = _mm_min_epu32(m, _mm_shuffle_epi32(m, 0xB1));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(m));
}

__m256i load8_u16_as_u32(const std::uint16_t* p) {
  return _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

constexpr std::uint32_t kInf = 0xFFFFFFFFU;

// min over k in [0, n) of (t[k] << 8 | k): the cost and its candidate, lowest first on ties.
// Eight candidates a vector, the last vector overlapping (a minimum may count an entry twice).
std::uint32_t packed_min(const std::uint16_t* t, int n) {
  if (n < 8) {
    std::uint32_t m = kInf;
    for (int k = 0; k < n; ++k) {
      const std::uint32_t pk =
          (static_cast<std::uint32_t>(t[k]) << 8U) | static_cast<std::uint32_t>(k);
      m = pk < m ? pk : m;
    }
    return m;
  }
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256i m = _mm256_set1_epi32(-1);
  for (int k = 0;; k += 8) {
    if (k > n - 8) k = n - 8;
    const __m256i kv = _mm256_add_epi32(lanes, _mm256_set1_epi32(k));
    m = _mm256_min_epu32(m, _mm256_or_si256(_mm256_slli_epi32(load8_u16_as_u32(t + k), 8), kv));
    if (k == n - 8) break;
  }
  return hmin_u32(m);
}

// min over k in [0, n), |k − best| > 1, of t[k]; kInf when there is none.
std::uint32_t runner_up(const std::uint16_t* t, int n, int best) {
  if (n < 8) {
    std::uint32_t m = kInf;
    for (int k = 0; k < n; ++k) {
      if (k >= best - 1 && k <= best + 1) continue;
      m = t[k] < m ? t[k] : m;
    }
    return m;
  }
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i lo = _mm256_set1_epi32(best - 2);  // excluded: lo < k < hi
  const __m256i hi = _mm256_set1_epi32(best + 2);
  __m256i m = _mm256_set1_epi32(-1);
  for (int k = 0;; k += 8) {
    if (k > n - 8) k = n - 8;
    const __m256i kv = _mm256_add_epi32(lanes, _mm256_set1_epi32(k));
    const __m256i excluded =
        _mm256_and_si256(_mm256_cmpgt_epi32(kv, lo), _mm256_cmpgt_epi32(hi, kv));
    m = _mm256_min_epu32(m, _mm256_or_si256(load8_u16_as_u32(t + k), excluded));
    if (k == n - 8) break;
  }
  return hmin_u32(m);
}

__m256i load16_u16(const std::uint16_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// Horizontal minimum of sixteen unsigned 16-bit words (PHMINPOSUW on the halves' minimum).
std::uint32_t hmin_u16(__m256i v) {
  const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m))) & 0xFFFFU;
}

// packed_min for n >= 16 on 16-bit lanes: the minimum, then the first candidate holding it.
std::uint32_t packed_min16(const std::uint16_t* t, int n) {
  __m256i m = load16_u16(t);
  for (int k = 16; k < n; k += 16)
    m = _mm256_min_epu16(m, load16_u16(t + (k > n - 16 ? n - 16 : k)));
  const std::uint32_t c1 = hmin_u16(m);
  const __m256i cv = _mm256_set1_epi16(static_cast<short>(c1));
  int k = 0;
  for (;; k += 16) {
    if (k > n - 16) k = n - 16;
    const auto hits =
        static_cast<unsigned>(_mm256_movemask_epi8(_mm256_cmpeq_epi16(load16_u16(t + k), cv)));
    if (hits != 0U) return (c1 << 8U) | static_cast<std::uint32_t>(k + __builtin_ctz(hits) / 2);
  }
}

// runner_up for n >= 16 on 16-bit lanes (costs are below 2^15, so 0xFFFF means none).
std::uint32_t runner_up16(const std::uint16_t* t, int n, int best) {
  const __m256i lanes = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m256i lo = _mm256_set1_epi16(static_cast<short>(best - 2));  // excluded: lo < k < hi
  const __m256i hi = _mm256_set1_epi16(static_cast<short>(best + 2));
  __m256i m = _mm256_set1_epi16(-1);
  for (int k = 0;; k += 16) {
    if (k > n - 16) k = n - 16;
    const __m256i kv = _mm256_add_epi16(lanes, _mm256_set1_epi16(static_cast<short>(k)));
    const __m256i excluded =
        _mm256_and_si256(_mm256_cmpgt_epi16(kv, lo), _mm256_cmpgt_epi16(hi, kv));
    m = _mm256_min_epu16(m, _mm256_or_si256(load16_u16(t + k), excluded));
    if (k == n - 16) break;
  }
  const std::uint32_t c2 = hmin_u16(m);
  return c2 == 0xFFFFU ? kInf : c2;
}

// right_best[xr − xr_lo] = min over k in [0, min(d − 1, xb − xr)] of (C(xr + k, k) << 8 | k)
// for xr in [xr_lo, xb], C(x, k) = cost[x · d + k]. Column by column, a window w holds in lane
// j the winner so far of xr = x − j: each column shifts it up one lane and adds its own
// candidates (C(x, j) for lane j), and lane d − 1 (xr = x − d + 1) is then final. Kept in
// vectors because a store-and-reload of the window one lane off per column stalls on store
// forwarding. Lanes from d on hold junk (the next column's costs) and never move down.
// NV = ⌈d / 8⌉ a constant, so the window stays in registers.
template <int NV>
void right_winners_n(const std::uint16_t* cost, int d, int xr_lo, int xb,
                     std::uint32_t* right_best) {
  __m256i w[NV];
  __m256i kv[NV];  // the candidates of each vector's lanes
  for (int i = 0; i < NV; ++i) {
    w[i] = _mm256_set1_epi32(-1);
    kv[i] = _mm256_setr_epi32(8 * i, 8 * i + 1, 8 * i + 2, 8 * i + 3, 8 * i + 4, 8 * i + 5,
                              8 * i + 6, 8 * i + 7);
  }
  const __m256i up = _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6);
  const __m256i last_lane = _mm256_set1_epi32((d - 1) & 7);
  const int last_vec = (d - 1) >> 3;
  const std::size_t du = sz(d);
  for (int x = xr_lo; x <= xb; ++x) {
    const std::uint16_t* t = cost + sz(x) * du;
    __m256i carry = _mm256_set1_epi32(-1);  // lane 0 of the first vector: xr = x, nothing yet
#pragma GCC unroll 16
    for (int i = 0; i < NV; ++i) {
      const __m256i rot = _mm256_permutevar8x32_epi32(w[i], up);
      const __m256i shifted = _mm256_blend_epi32(rot, carry, 0x01);
      carry = rot;  // its lane 0 is this vector's lane 7, the next vector's new lane 0
      const __m256i pk = _mm256_or_si256(_mm256_slli_epi32(load8_u16_as_u32(t + 8 * i), 8), kv[i]);
      w[i] = _mm256_min_epu32(shifted, pk);
    }
    const int done = x - d + 1;
    if (done >= xr_lo) {
      right_best[done - xr_lo] = static_cast<std::uint32_t>(
          _mm256_cvtsi256_si32(_mm256_permutevar8x32_epi32(w[last_vec], last_lane)));
    }
  }
  // xr > xb − d + 1 have fewer than d candidates (columns up to xb): their lanes as they are.
  alignas(32) std::uint32_t lanes_out[8 * NV] = {};
  for (int i = 0; i < NV; ++i)
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes_out + 8 * i), w[i]);
  for (int j = 0; j < d - 1; ++j) {
    const int xr = xb - j;
    if (xr < xr_lo) break;
    right_best[xr - xr_lo] = lanes_out[j];
  }
}

void right_winners(const std::uint16_t* cost, int d, int xr_lo, int xb, std::uint32_t* right_best) {
  switch ((d + 7) / 8) {
    case 1:
      return right_winners_n<1>(cost, d, xr_lo, xb, right_best);
    case 2:
      return right_winners_n<2>(cost, d, xr_lo, xb, right_best);
    case 3:
      return right_winners_n<3>(cost, d, xr_lo, xb, right_best);
    case 4:
      return right_winners_n<4>(cost, d, xr_lo, xb, right_best);
    case 5:
      return right_winners_n<5>(cost, d, xr_lo, xb, right_best);
    case 6:
      return right_winners_n<6>(cost, d, xr_lo, xb, right_best);
    case 7:
      return right_winners_n<7>(cost, d, xr_lo, xb, right_best);
    case 8:
      return right_winners_n<8>(cost, d, xr_lo, xb, right_best);
    case 9:
      return right_winners_n<9>(cost, d, xr_lo, xb, right_best);
    case 10:
      return right_winners_n<10>(cost, d, xr_lo, xb, right_best);
    case 11:
      return right_winners_n<11>(cost, d, xr_lo, xb, right_best);
    case 12:
      return right_winners_n<12>(cost, d, xr_lo, xb, right_best);
    case 13:
      return right_winners_n<13>(cost, d, xr_lo, xb, right_best);
    case 14:
      return right_winners_n<14>(cost, d, xr_lo, xb, right_best);
    case 15:
      return right_winners_n<15>(cost, d, xr_lo, xb, right_best);
    default:
      return right_winners_n<16>(cost, d, xr_lo, xb, right_best);  // 128 candidates at most
  }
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
  // The border pixels as one block of 32 from rows with the border column replicated
  // kRadius times (what the clamp reads), pixels 0 .. 31 or w − 32 .. w − 1; the block's
  // other pixels get their own census again (or one outside [xa, xb], which is unused).
  constexpr int kPadded = 32 + 2 * kRadius;
  std::uint8_t border[2 * kRadius + 1][kPadded];
  const std::uint8_t* border_rows[2 * kRadius + 1];
  for (int dy = 0; dy <= 2 * kRadius; ++dy)
    border_rows[dy] = border[dy];
  if (xa < ia) {
    for (int dy = 0; dy <= 2 * kRadius; ++dy) {
      std::memset(border[dy], rows.row[dy][0], kRadius);
      std::memcpy(border[dy] + kRadius, rows.row[dy], 32 + kRadius);
    }
    census32(border_rows, kRadius, 0, w, reversed, planes, stride);
  }
  int x = ia;
  for (; x + 31 <= ib; x += 32)
    census32(rows.row, x, x, w, reversed, planes, stride);
  if (x <= ib) census32(rows.row, ib - 31, ib - 31, w, reversed, planes, stride);  // overlaps
  if (xb > ib) {
    for (int dy = 0; dy <= 2 * kRadius; ++dy) {
      std::memcpy(border[dy], rows.row[dy] + (w - 32 - kRadius), 32 + kRadius);
      std::memset(border[dy] + 32 + kRadius, rows.row[dy][w - 1], kRadius);
    }
    census32(border_rows, kRadius, w - 32, w, reversed, planes, stride);
  }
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

void window_sums_avx2(const std::uint8_t* pcost, int xa, int xb, int r, int d, std::uint16_t* h,
                      std::uint16_t* v) {
  switch (r) {
    case 0:
      return window_sums_r<0>(pcost, xa, xb, d, h, v);
    case 1:
      return window_sums_r<1>(pcost, xa, xb, d, h, v);
    case 2:
      return window_sums_r<2>(pcost, xa, xb, d, h, v);
    case 3:
      return window_sums_r<3>(pcost, xa, xb, d, h, v);
    case 4:
      return window_sums_r<4>(pcost, xa, xb, d, h, v);
    default:
      return window_sums_r<5>(pcost, xa, xb, d, h, v);
  }
}

void select_row_avx2(const std::uint16_t* cost, const std::uint32_t* tex_sum, const SelectParams& p,
                     std::uint32_t* right_best, float* orow, SelectCounts& st) {
  const int d = p.d;
  const std::size_t du = sz(d);
  const auto unique_num = static_cast<std::uint64_t>(100 - p.uniqueness_percent);
  const int xr_lo = maxi(0, p.x0 - (d - 1));
  if (p.lr_tolerance_px >= 0) right_winners(cost, d, xr_lo, p.xb, right_best);
  for (int x = p.x0; x <= p.x1; ++x) {
    float& o = orow[x - p.x0];
    o = kNoDisparity;
    ++st.pixels;
    if (tex_sum[x] < p.tex_min) continue;
    ++st.textured;
    if (!p.search_left_border && x < d - 1) continue;
    const std::uint16_t* t = cost + sz(x) * du;
    const int dmax = mini(d - 1, x);
    if (dmax < 1) continue;
    const int n = dmax + 1;
    const std::uint32_t packed = n >= 16 ? packed_min16(t, n) : packed_min(t, n);
    const int best = static_cast<int>(packed & 0xFFU);
    const std::uint32_t c1 = packed >> 8U;
    const std::uint32_t c2 = n >= 16 ? runner_up16(t, n, best) : runner_up(t, n, best);
    if (c2 != kInf &&
        static_cast<std::uint64_t>(c2) * unique_num < static_cast<std::uint64_t>(c1) * 100U) {
      continue;
    }
    if (p.lr_tolerance_px >= 0) {
      const int rd = static_cast<int>(right_best[x - best - xr_lo] & 0xFFU);
      const int diff = rd > best ? rd - best : best - rd;
      if (diff > p.lr_tolerance_px) continue;
    }
    float disp = static_cast<float>(best);
    if (p.subpixel && best > 0 && best < dmax) {
      const auto cm = static_cast<float>(t[best - 1]);
      const auto c0 = static_cast<float>(t[best]);
      const auto cp = static_cast<float>(t[best + 1]);
      const float rise = (cm > cp ? cm : cp) - c0;
      if (rise > 0.0F) disp += 0.5F * (cm - cp) / rise;
    }
    o = disp;
    ++st.valid;
  }
}

}  // namespace parallax::perception::census_x86

#endif  // PARALLAX_STEREO_X86_CENSUS && __AVX2__
