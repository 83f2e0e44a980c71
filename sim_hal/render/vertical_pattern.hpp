// Vertical surfaces (walls, part sides) along one image column: the surface coordinate u is
// fixed and only the height changes, so the texel column pair, its filter weight and the
// pattern's constants are worked out once (VerticalColumn) and then a chunk of rows is
// shaded in loops the compiler vectorises. Both casters use it, so they agree.
//
// Horizontal filtering: stereo disparity is horizontal, and point-sampled texel edges would
// snap to pixel centres, differently in each eye; so each pixel averages the (at most two)
// texel columns its footprint covers, by area (and patterns average their edges, see
// odd_fraction). Rows stay point-sampled.
#pragma once

#include <algorithm>
#include <cstdint>

#include "sim_hal/render/surface_pattern.hpp"
#include "sim_hal/render/surface_style.hpp"
#include "sim_hal/render/texture_bank.hpp"

namespace parallax::sim {

inline constexpr int kVerticalChunk = 64;  // rows per vertical_albedo call, at most

struct VerticalColumn {
  const std::uint8_t* col_a = nullptr;  // left texel column of the level, row 0
  const std::uint8_t* col_b = nullptr;  // the one to its right
  float w_b = 0.0f;                     // area weight of col_b in each pixel
  int level = 0;
  int log2_side = TextureBank::kLog2Size;
  int mask = TextureBank::kSize - 1;
  float inv_texel_m = 100.0f;
  int offset_v = 0;
  float albedo = 128.0f;
  PatternSpan pattern{};

  // Surface coordinate u_m seen at mip `level` by a pixel `width_m` wide on the surface,
  // to be shaded with pattern P.
  template <Pattern P>
  static VerticalColumn make(const TextureBank& bank, const SurfaceStyle& s, double u_m, int level,
                             double width_m) {
    VerticalColumn c;
    const double texels_per_m = static_cast<double>(s.inv_texel_m) / (1 << level);
    const double centre = (u_m * static_cast<double>(s.inv_texel_m) + s.offset_u) / (1 << level);
    const double half = std::min(0.5 * width_m * texels_per_m, 0.5);  // ≤ one texel wide
    const int first = floor_int(centre - half);
    const double into_b = centre + half - (first + 1);
    c.w_b = into_b > 0.0 ? static_cast<float>(into_b / (2.0 * half)) : 0.0f;
    c.level = level;
    c.log2_side = TextureBank::kLog2Size - level;
    c.mask = (1 << c.log2_side) - 1;
    c.col_a = bank.level_data(level) + (first & c.mask);
    c.col_b = bank.level_data(level) + ((first + 1) & c.mask);
    c.inv_texel_m = s.inv_texel_m;
    c.offset_v = s.offset_v;
    c.albedo = s.albedo;
    c.pattern = pattern_span<P>(static_cast<float>(u_m), footprint_of(s, level),
                                static_cast<float>(width_m));
    return c;
  }
};

// Albedo × pattern at heights z_m[i] ≥ 0, i < n ≤ kVerticalChunk.
template <Pattern P>
void vertical_albedo(const VerticalColumn& col, const float* __restrict z_m, int n,
                     float* __restrict albedo) {
  alignas(16) int row[kVerticalChunk];
  for (int i = 0; i < n; ++i) {
    // Heights and offsets are ≥ 0, so truncation is floor.
    const int iv = static_cast<int>(z_m[i] * col.inv_texel_m) + col.offset_v;
    row[i] = ((iv >> col.level) & col.mask) << col.log2_side;
  }
  alignas(16) float a[kVerticalChunk];
  alignas(16) float b[kVerticalChunk];
  for (int i = 0; i < n; ++i) {
    a[i] = col.col_a[row[i]];
    b[i] = col.col_b[row[i]];
  }
  for (int i = 0; i < n; ++i) {
    albedo[i] = col.albedo * pattern_factor<P>(a[i] + col.w_b * (b[i] - a[i]), col.pattern, z_m[i]);
  }
}

}  // namespace parallax::sim
