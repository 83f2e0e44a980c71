// A surface's look before lighting, as data: grey albedo, pattern, texel size and seeded
// offsets (the patterns themselves are in surface_pattern.hpp, floor_pattern.hpp and
// vertical_pattern.hpp). Parts use the World's Texture; floor and walls have their own
// patterns (floor tiles with grout, plaster walls with a skirting board).
//
// Every pattern carries seeded noise from the TextureBank, so even "plain" surfaces give a
// block matcher something to lock on to. The mip level follows the pixel's footprint on
// the surface; regular patterns (stripes, checks, grout) fade to their mean once they are
// finer than a pixel instead of aliasing.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <type_traits>

#include "sim_hal/render/hash.hpp"
#include "sim_hal/render/texture_bank.hpp"
#include "sim_hal/world/world.hpp"

// Per-pixel helpers must inline into the casters' loops whatever the heuristics say.
#define PARALLAX_RENDER_INLINE [[gnu::always_inline]] inline

namespace parallax::sim {

enum class Pattern : std::uint8_t {
  kPlain,
  kStripes,
  kChecker,
  kNoise,
  kCloth,
  kFloorTiles,
  kWallPlaster,
};

struct SurfaceStyle {
  float albedo = 128.0f;  // grey level under full light, 0..255
  Pattern pattern = Pattern::kNoise;
  float texel_m = 0.01f;  // size of a level-0 texel on this surface
  float inv_texel_m = 100.0f;
  std::int32_t offset_u = 0;  // texel offsets, so surfaces sharing the tile differ
  std::int32_t offset_v = 0;
  std::uint32_t cell_seed = 0;  // per-cell variation (floor tiles)
};

// Luma of an sRGB colour (ITU-R BT.601 weights), as an 8-bit grey camera would see it.
inline float grey_of(Rgb c) {
  return 0.299f * static_cast<float>(c.r) + 0.587f * static_cast<float>(c.g) +
         0.114f * static_cast<float>(c.b);
}

SurfaceStyle part_style(const Part& p, std::uint64_t world_seed, int obstacle_id, int part_index);
SurfaceStyle floor_style(std::uint64_t world_seed);
SurfaceStyle wall_style(std::uint64_t world_seed, int wall_index);

inline constexpr double kMipBias = 8.0;

PARALLAX_RENDER_INLINE int floor_int(double x) {
  const int i = static_cast<int>(x);
  return x < static_cast<double>(i) ? i - 1 : i;
}

// Mip level for a pixel footprint of area `footprint_sq_m2` on the surface: the finest
// level whose texels are at least √2 pixels wide (1.4..2.8 px). Point-sampling texels of
// about one pixel aliases, differently in each eye, and block matching then misses by
// most of a pixel; texels of two pixels keep the views consistent. Reads the exponent bits
// instead of calling log2 because this runs per pixel.
inline int mip_level(const SurfaceStyle& s, double footprint_sq_m2) {
  // level = floor(log2(footprint / texel) + 1.5) = floor(log2(8·footprint² / texel²) / 2).
  const double r2 = kMipBias * footprint_sq_m2 * static_cast<double>(s.inv_texel_m) *
                    static_cast<double>(s.inv_texel_m);
  if (!(r2 >= 2.0)) return 0;
  const int log2_r2 = static_cast<int>((std::bit_cast<std::uint64_t>(r2) >> 52) & 0x7ff) - 1023;
  return std::min(log2_r2 >> 1, TextureBank::kLevels - 1);
}

// Contrast left for a regular pattern of feature size `feature_m` at this footprint: 1 while
// the pixel is at most half a feature, fading to 0 at two features.
PARALLAX_RENDER_INLINE float pattern_contrast(float footprint_m, float feature_m) {
  const float c = (2.0f * feature_m - footprint_m) / (1.5f * feature_m);
  return c > 1.0f ? 1.0f : (c > 0.0f ? c : 0.0f);
}

PARALLAX_RENDER_INLINE int floor_int(float x) {
  const int i = static_cast<int>(x);
  return i - static_cast<int>(x < static_cast<float>(i));
}

inline float footprint_of(const SurfaceStyle& s, int level) {
  return s.texel_m * static_cast<float>(1 << level);
}

}  // namespace parallax::sim
