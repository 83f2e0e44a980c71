// AVX-512 window sums and winner selection of the census matcher: census_x86_avx2.cpp's
// window_sums and select_row on 512-bit vectors, with AVX-512BW masks for the tails instead of
// overlapping or scalar remainders, so every lane computes what the AVX2 version computes (the
// same sums modulo 2^16, the same winners and ties, the same float fit). Window sums: 64 flat
// entries per step. Selection: a pixel's candidates (d <= 128) sit in at most four vectors of
// 32 words, loaded once with the lanes beyond the pixel's candidates set to 0xFFFF (costs are
// below 2^15); the minimum and its first candidate (a compare mask's lowest bit) come from
// those registers, and the uniqueness check is one masked compare per vector against the
// threshold the runner-up must not undercut (no second horizontal minimum). The right image's
// winners: census_x86_avx2.cpp's sliding window with 16 lanes a vector, shifted by VALIGND.
// Like census_x86_avx512.cpp, this file alone is compiled with the AVX-512 flags, runs only
// after the matcher's __builtin_cpu_supports checks and shares no inline code with other files.
#include "firmware/perception/stereo/census_x86.hpp"

#if defined(PARALLAX_STEREO_X86_CENSUS) && defined(__AVX512BW__) && defined(__AVX512VL__)

#include <immintrin.h>

// GCC 12's AVX-512 headers build many intrinsics from an explicitly undefined vector, which
// -Wuninitialized reports at every use (GCC bug 105593); the values are defined.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "firmware/perception/stereo/stereo_types.hpp"

namespace parallax::perception::census_x86 {
namespace {

constexpr unsigned kMagicShift = 40;  // select_row_n's division by a multiply

int maxi(int a, int b) {
  return a > b ? a : b;
}

int mini(int a, int b) {
  return a < b ? a : b;
}

std::size_t sz(int v) {
  return static_cast<std::size_t>(v);
}

// The lowest n bits of a 32-lane mask (n clamped to [0, 32]).
__mmask32 lanes_below(int n) {
  if (n >= 32) return static_cast<__mmask32>(0xFFFFFFFFU);
  if (n <= 0) return 0;
  return static_cast<__mmask32>((1U << static_cast<unsigned>(n)) - 1U);
}

__m512i load64_u8(const std::uint8_t* p) {
  return _mm512_loadu_si512(p);
}

__m256i load32_u8(const std::uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

void update_hv(__m512i sum, std::uint16_t* h, std::uint16_t* v) {
  const __m512i old = _mm512_loadu_si512(h);
  _mm512_storeu_si512(v, _mm512_add_epi16(_mm512_loadu_si512(v), _mm512_sub_epi16(sum, old)));
  _mm512_storeu_si512(h, sum);
}

template <int R>
void window_sums_r(const std::uint8_t* pcost, int xa, int xb, int d, std::uint16_t* h,
                   std::uint16_t* v) {
  const std::size_t du = sz(d);
  const std::size_t end = sz(xb + 1) * du;
  std::size_t i = sz(xa) * du;
  const std::uint8_t* p = pcost - sz(R) * du;  // column x − R
  // 64 entries at a time, the first up to five terms added as bytes (pixel costs are at
  // most 48, 5 · 48 < 256), the rest after widening.
  constexpr int kByteTerms = 2 * R + 1 < 5 ? 2 * R + 1 : 5;
  for (; i + 64 <= end; i += 64) {
    __m512i bytes = load64_u8(p + i);
#pragma GCC unroll 4
    for (int o = 1; o < kByteTerms; ++o)
      bytes = _mm512_add_epi8(bytes, load64_u8(p + i + sz(o) * du));
    __m512i lo = _mm512_cvtepu8_epi16(_mm512_castsi512_si256(bytes));
    __m512i hi = _mm512_cvtepu8_epi16(_mm512_extracti64x4_epi64(bytes, 1));
#pragma GCC unroll 6
    for (int o = kByteTerms; o <= 2 * R; ++o) {
      lo = _mm512_add_epi16(lo, _mm512_cvtepu8_epi16(load32_u8(p + i + sz(o) * du)));
      hi = _mm512_add_epi16(hi, _mm512_cvtepu8_epi16(load32_u8(p + i + sz(o) * du + 32)));
    }
    update_hv(lo, h + i, v + i);
    update_hv(hi, h + i + 32, v + i + 32);
  }
  // The last < 64 entries in masked blocks of 32 (masked-off lanes are neither read nor
  // written, so nothing past the row is touched).
  for (; i < end; i += 32) {
    const __mmask32 m = lanes_below(static_cast<int>(end - i));
    __m512i sum = _mm512_cvtepu8_epi16(_mm256_maskz_loadu_epi8(m, p + i));
#pragma GCC unroll 10
    for (int o = 1; o <= 2 * R; ++o)
      sum = _mm512_add_epi16(sum,
                             _mm512_cvtepu8_epi16(_mm256_maskz_loadu_epi8(m, p + i + sz(o) * du)));
    const __m512i old = _mm512_maskz_loadu_epi16(m, h + i);
    const __m512i vv = _mm512_maskz_loadu_epi16(m, v + i);
    _mm512_mask_storeu_epi16(v + i, m, _mm512_add_epi16(vv, _mm512_sub_epi16(sum, old)));
    _mm512_mask_storeu_epi16(h + i, m, sum);
  }
}

// Horizontal minimum of 32 unsigned words (PHMINPOSUW on the quarters' minimum).
std::uint32_t hmin_u16(__m512i v) {
  const __m256i m4 = _mm256_min_epu16(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1));
  const __m128i m2 = _mm_min_epu16(_mm256_castsi256_si128(m4), _mm256_extracti128_si256(m4, 1));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m2))) & 0xFFFFU;
}

// Lanes best − 1 .. best + 1 of vector q (candidates 32q .. 32q + 31).
__mmask32 excluded_lanes(int best, int q) {
  const int s = best - 1 - 32 * q;  // the first excluded candidate's lane
  if (s >= 32 || s <= -3) return 0;
  const std::uint64_t bits =
      s >= 0 ? (7ULL << static_cast<unsigned>(s)) : (7ULL >> static_cast<unsigned>(-s));
  return static_cast<__mmask32>(bits & 0xFFFFFFFFULL);
}

// right_best[xr − xr_lo] = min over k in [0, min(d − 1, xb − xr)] of (C(xr + k, k) << 8 | k):
// census_x86_avx2.cpp's right_winners_n (the window, its lanes and their junk beyond d alike)
// with 16 lanes a vector; the last vector's loads are masked to the row's d entries.
// NV = ⌈d / 16⌉, so the last window lane d − 1 is in vector NV − 1.
template <int NV>
void right_winners_n(const std::uint16_t* cost, int d, int xr_lo, int xb,
                     std::uint32_t* right_best) {
  __m512i w[NV];
  __m512i kv[NV];  // the candidates of each vector's lanes
  const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (int i = 0; i < NV; ++i) {
    w[i] = _mm512_set1_epi32(-1);
    kv[i] = _mm512_add_epi32(lanes, _mm512_set1_epi32(16 * i));
  }
  const auto last_mask = static_cast<__mmask16>(lanes_below(d - 16 * (NV - 1)));
  const __m512i last_lane = _mm512_set1_epi32((d - 1) & 15);
  const __m512i none = _mm512_set1_epi32(-1);
  const std::size_t du = sz(d);
  for (int x = xr_lo; x <= xb; ++x) {
    const std::uint16_t* t = cost + sz(x) * du;
#pragma GCC unroll 8
    for (int i = NV - 1; i >= 0; --i) {  // from the top, so w[i − 1] is still the old one
      // Lane j takes lane j − 1; lane 0 takes the previous vector's lane 15 (none for i = 0).
      const __m512i shifted = _mm512_alignr_epi32(w[i], i > 0 ? w[i - 1] : none, 15);
      const __m256i c = i == NV - 1
                            ? _mm256_maskz_loadu_epi16(last_mask, t + 16 * i)
                            : _mm256_loadu_si256(reinterpret_cast<const __m256i*>(t + 16 * i));
      const __m512i pk = _mm512_or_si512(_mm512_slli_epi32(_mm512_cvtepu16_epi32(c), 8), kv[i]);
      w[i] = _mm512_min_epu32(shifted, pk);
    }
    const int done = x - d + 1;
    if (done >= xr_lo) {
      right_best[done - xr_lo] = static_cast<std::uint32_t>(_mm_cvtsi128_si32(
          _mm512_castsi512_si128(_mm512_permutexvar_epi32(last_lane, w[NV - 1]))));
    }
  }
  // xr > xb − d + 1 have fewer than d candidates (columns up to xb): their lanes as they are.
  alignas(64) std::uint32_t lanes_out[16 * NV] = {};
  for (int i = 0; i < NV; ++i)
    _mm512_store_si512(lanes_out + 16 * i, w[i]);
  for (int j = 0; j < d - 1; ++j) {
    const int xr = xb - j;
    if (xr < xr_lo) break;
    right_best[xr - xr_lo] = lanes_out[j];
  }
}

void right_winners(const std::uint16_t* cost, int d, int xr_lo, int xb, std::uint32_t* right_best) {
  switch ((d + 15) / 16) {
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
    default:
      return right_winners_n<8>(cost, d, xr_lo, xb, right_best);  // 128 candidates at most
  }
}

// select_row_avx2 with a pixel's NZ = ⌈d / 32⌉ candidate vectors kept in registers.
template <int NZ>
void select_row_n(const std::uint16_t* cost, const std::uint32_t* tex_sum, const SelectParams& p,
                  std::uint32_t* right_best, float* orow, SelectCounts& st) {
  const int d = p.d;
  const std::size_t du = sz(d);
  const auto unique_num = static_cast<std::uint64_t>(100 - p.uniqueness_percent);
  // ⌊a / u⌋ = (a · magic) >> 40 for a < 2^20 (a = c1 · 100 + u − 1 < 121 · 48 · 100 + 100):
  // magic = ⌈2^40 / u⌉ exceeds 2^40 / u by less than 1, which adds less than a / 2^40 < 2^−20
  // to a / u, and a / u is at least 1 / u <= 1/100 below the next integer.
  const std::uint64_t magic = ((1ULL << kMagicShift) + unique_num - 1U) / unique_num;
  const int xr_lo = maxi(0, p.x0 - (d - 1));
  if (p.lr_tolerance_px >= 0) right_winners(cost, d, xr_lo, p.xb, right_best);
  const __m512i ones = _mm512_set1_epi16(-1);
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
    __m512i c[NZ];
#pragma GCC unroll 4
    for (int q = 0; q < NZ; ++q)
      c[q] = _mm512_mask_loadu_epi16(ones, lanes_below(n - 32 * q), t + 32 * q);
    __m512i m = c[0];
#pragma GCC unroll 4
    for (int q = 1; q < NZ; ++q)
      m = _mm512_min_epu16(m, c[q]);
    const std::uint32_t c1 = hmin_u16(m);
    const __m512i c1v = _mm512_set1_epi16(static_cast<short>(c1));
    int best = 0;
#pragma GCC unroll 4
    for (int q = 0; q < NZ; ++q) {
      const auto hits = static_cast<std::uint32_t>(_mm512_cmpeq_epi16_mask(c[q], c1v));
      if (hits != 0U) {
        best = 32 * q + __builtin_ctz(hits);
        break;
      }
    }
    // The runner-up c2 fails the check (c2 · u < c1 · 100) exactly when some candidate
    // outside best ± 1 costs less than ⌈c1 · 100 / u⌉: one masked compare per vector instead
    // of a second horizontal minimum. Lanes beyond the pixel's candidates hold 0xFFFF, which
    // no threshold exceeds.
    const std::uint64_t thr =
        ((static_cast<std::uint64_t>(c1) * 100U + unique_num - 1U) * magic) >> kMagicShift;
    const __m512i thrv = _mm512_set1_epi16(static_cast<short>(thr < 0xFFFFU ? thr : 0xFFFFU));
    std::uint32_t rivals = 0;
#pragma GCC unroll 4
    for (int q = 0; q < NZ; ++q) {
      rivals |= static_cast<std::uint32_t>(
          _mm512_mask_cmplt_epu16_mask(~excluded_lanes(best, q), c[q], thrv));
    }
    if (rivals != 0U) continue;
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

}  // namespace

void window_sums_avx512(const std::uint8_t* pcost, int xa, int xb, int r, int d, std::uint16_t* h,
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

void select_row_avx512(const std::uint16_t* cost, const std::uint32_t* tex_sum,
                       const SelectParams& p, std::uint32_t* right_best, float* orow,
                       SelectCounts& st) {
  switch ((p.d + 31) / 32) {
    case 1:
      return select_row_n<1>(cost, tex_sum, p, right_best, orow, st);
    case 2:
      return select_row_n<2>(cost, tex_sum, p, right_best, orow, st);
    case 3:
      return select_row_n<3>(cost, tex_sum, p, right_best, orow, st);
    default:
      return select_row_n<4>(cost, tex_sum, p, right_best, orow, st);  // 128 candidates at most
  }
}

}  // namespace parallax::perception::census_x86

#endif  // PARALLAX_STEREO_X86_CENSUS && __AVX512BW__ && __AVX512VL__
