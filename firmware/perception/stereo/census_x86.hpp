// Internal to the census matcher on x86-64: the 7×7 census and the per-pixel Hamming costs
// with AVX2, 32 pixels or 32 candidate disparities per vector, in the byte-plane layout of
// census_neon.hpp (plane j holds bits 47 − 8j .. 40 − 8j of census_matcher.cpp's 48-bit word),
// so the popcount of the XOR is the sum over the planes and the costs equal the scalar
// matcher's. census_x86_avx2.cpp is the only file built with -mavx2; the matcher calls these
// entry points only after its __builtin_cpu_supports("avx2") check, so the firmware still runs
// (scalar) on a CPU without AVX2.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__x86_64__)
#define PARALLAX_STEREO_X86_CENSUS 1

namespace parallax::perception::census_x86 {

inline constexpr int kPlanes = 6;

// Bytes per plane for images up to max_width_px wide: the reversed right planes are read up
// to 127 + 31 entries past the pixel (candidates beyond the image are replaced afterwards).
inline constexpr std::size_t plane_stride(int max_width_px) {
  return static_cast<std::size_t>(max_width_px) + 128U + 32U;
}

// Bytes the cost rows need beyond (pb + 1) · d: the last vector store of a row may run past
// its d entries.
inline constexpr std::size_t kCostPadBytes = 32;

// The seven image rows y − 3 .. y + 3 (clamped to the image by the caller) and the width.
struct CensusRows {
  const std::uint8_t* row[7];
  int width_px;
};

// Census of the centre row, columns [xa, xb] (neighbour columns clamped at the border), into
// planes[j · stride + i] with i = x, or i = width − 1 − x when reversed.
void census_planes_avx2(const CensusRows& rows, int xa, int xb, bool reversed, std::uint8_t* planes,
                        std::size_t stride);

// cost[x · d + k] for x in [pa, pb], k in [0, d): popcount(L(x) ^ R(x − k)) for k <= x, else
// 48 (the scalar matcher's rule). left: census_planes of the left row over [pa, pb];
// right_rev: reversed census_planes of the right row over [max(0, pa − d + 1), pb]. cost needs
// kCostPadBytes beyond (pb + 1) · d.
void pixel_costs_avx2(const std::uint8_t* left, const std::uint8_t* right_rev, std::size_t stride,
                      int width_px, int pa, int pb, int d, std::uint8_t* cost);

// The window sums of one cost row: for the flat entries i of columns [xa, xb] (i = x · d + k),
// h_new = Σ_{o = −r..r} pcost[i + o · d]; v[i] += h_new − h[i] (modulo 2^16, the matcher's
// arithmetic); h[i] = h_new. pcost, h and v point at column 0; pcost columns xa − r .. xb + r
// must hold costs (the caller replicates the image's border columns). d >= 16.
void window_sums_avx2(const std::uint8_t* pcost, int xa, int xb, int r, int d, std::uint16_t* h,
                      std::uint16_t* v);

// pixel_costs_avx2 with AVX512_BITALG's byte popcount (census_x86_avx512.cpp): the same bytes.
// Only on a CPU with AVX512BW, AVX512VL and AVX512_BITALG.
void pixel_costs_avx512bitalg(const std::uint8_t* left, const std::uint8_t* right_rev,
                              std::size_t stride, int width_px, int pa, int pb, int d,
                              std::uint8_t* cost);

struct SelectParams {
  int d = 0;            // candidates
  int x0 = 0, x1 = -1;  // output columns
  int xb = 0;           // last column with costs (cost columns max(0, x0 − d + 1) .. xb)
  std::uint32_t tex_min = 0;
  int uniqueness_percent = 0;
  int lr_tolerance_px = 0;  // < 0: no left-right check
  bool search_left_border = true;
  bool subpixel = true;
};

struct SelectCounts {
  int pixels = 0;
  int textured = 0;
  int valid = 0;
};

// census_matcher.cpp's select_row for 16-bit costs (same checks, same ties, same floats):
// orow[x − x0] for x in [x0, x1]. right_best: scratch of at least xb − max(0, x0 − d + 1) + 1
// words, where the right image's packed winners are built for the whole row at once
// (vectorised along the candidates) instead of per pixel. cost is read up to 8 entries past
// column xb's (lanes that are not used).
void select_row_avx2(const std::uint16_t* cost, const std::uint32_t* tex_sum, const SelectParams& p,
                     std::uint32_t* right_best, float* orow, SelectCounts& st);

// window_sums_avx2 and select_row_avx2 on 512-bit vectors with AVX-512BW masks for the tails
// (census_x86_avx512_select.cpp): the same sums modulo 2^16, the same orow, counts and
// right_best words. They read nothing past the cost rows (masked loads). Only on a CPU with
// AVX512F, AVX512BW and AVX512VL.
void window_sums_avx512(const std::uint8_t* pcost, int xa, int xb, int r, int d, std::uint16_t* h,
                        std::uint16_t* v);
void select_row_avx512(const std::uint16_t* cost, const std::uint32_t* tex_sum,
                       const SelectParams& p, std::uint32_t* right_best, float* orow,
                       SelectCounts& st);

}  // namespace parallax::perception::census_x86

#endif
