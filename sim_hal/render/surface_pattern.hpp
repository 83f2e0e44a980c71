// Surface patterns (the World's Texture, and the walls' plaster): a brightness factor
// around 1 from the seeded texel value, plus regular stripes or checks. Everything that is
// fixed along one image column of a surface (u, the pixel's width, the contrast left at
// this distance) is worked out once in a PatternSpan, so that the per-row part is cheap
// and branch-free and loops over it vectorise.
//
// Stripe and check edges are averaged over the pixel's width along u (a square wave's
// mean over the pixel), so they land between pixels with the right grey instead of
// snapping to pixel centres differently in each eye.
#pragma once

#include <cstdint>
#include <type_traits>

#include "sim_hal/render/surface_style.hpp"
#include "sim_hal/render/texture_bank.hpp"

namespace parallax::sim {

PARALLAX_RENDER_INLINE float clamp01(float x) {
  x = x > 0.0f ? x : 0.0f;  // selects: min/max instructions, also in vector loops
  return x < 1.0f ? x : 1.0f;
}

// Integral from 0 of the square wave that is 1 where floor(x) is odd.
PARALLAX_RENDER_INLINE float odd_integral(float x) {
  const float pairs = static_cast<float>(floor_int(0.5f * x));
  return pairs + clamp01(x - 2.0f * pairs - 1.0f);
}

// Fraction of [x − half, x + half] on which floor is odd; a point sample if half ≈ 0.
inline float odd_fraction(float x, float half) {
  if (half < 1e-6f) return static_cast<float>(floor_int(x) & 1);
  return (odd_integral(x + half) - odd_integral(x - half)) / (2.0f * half);
}

inline constexpr float kStripesPerM = 25.0f;  // 4 cm bands
inline constexpr float kChecksPerM = 10.0f;   // 10 cm checks

struct PatternSpan {
  float u_m = 0.0f;
  float k = 0.0f;          // band contrast left at this footprint (stripes, checks)
  float half = 0.0f;       // stripes: half the pixel's width, in bands
  float inv_width = 0.0f;  // stripes: 1 / (2·half); 0 for a point sample
  float wide = 0.0f;       // stripes: 1 if filtered, 0 for a point sample
  float odd_u = 0.0f;      // checks: fraction of the pixel on odd u cells
};

// Surface coordinate u_m seen with texel footprint `footprint_m` by a pixel `width_u_m`
// wide along u (0: point sample).
template <Pattern P>
PatternSpan pattern_span(float u_m, float footprint_m, float width_u_m) {
  PatternSpan s;
  s.u_m = u_m;
  if constexpr (P == Pattern::kStripes) {
    s.k = 0.25f * pattern_contrast(footprint_m, 1.0f / kStripesPerM);
    s.half = 0.5f * kStripesPerM * width_u_m;
    s.wide = s.half > 1e-6f ? 1.0f : 0.0f;
    s.inv_width = s.half > 1e-6f ? 1.0f / (2.0f * s.half) : 0.0f;
  } else if constexpr (P == Pattern::kChecker) {
    s.k = 0.28f * pattern_contrast(footprint_m, 1.0f / kChecksPerM);
    s.odd_u = odd_fraction(u_m * kChecksPerM, 0.5f * kChecksPerM * width_u_m);
  }
  return s;
}

// The pattern's brightness factor at height (or v) v_m, given the texel value there
// (centred on 128). Branch-free.
template <Pattern P>
PARALLAX_RENDER_INLINE float pattern_factor(float texel, const PatternSpan& s, float v_m) {
  const float c = (texel - 128.0f) * (1.0f / 128.0f);
  if constexpr (P == Pattern::kPlain) {
    return 1.0f + 0.25f * c;
  } else if constexpr (P == Pattern::kNoise) {
    return 1.0f + 0.9f * c;
  } else if constexpr (P == Pattern::kCloth) {
    return 1.0f + 0.6f * c;
  } else if constexpr (P == Pattern::kStripes) {
    // Diagonal bands, so they carry both horizontal and vertical edges.
    const float x = (s.u_m + v_m) * kStripesPerM;
    const float area = (odd_integral(x + s.half) - odd_integral(x - s.half)) * s.inv_width;
    const auto point = static_cast<float>(floor_int(x) & 1);
    const float odd = point + s.wide * (area - point);
    return (1.0f + s.k - 2.0f * s.k * odd) * (1.0f + 0.35f * c);
  } else if constexpr (P == Pattern::kChecker) {
    // Odd cells are where the u and v parities differ.
    const auto v_odd = static_cast<float>(floor_int(v_m * kChecksPerM) & 1);
    const float odd = s.odd_u + v_odd * (1.0f - 2.0f * s.odd_u);
    return (1.0f + s.k - 2.0f * s.k * odd) * (1.0f + 0.35f * c);
  } else {
    static_assert(P == Pattern::kWallPlaster, "the floor has floor_pattern.hpp");
    const float skirting = v_m < 0.1f ? 1.0f : 0.0f;  // the bottom 10 cm
    const float plaster = 1.0f + 0.6f * c;
    return plaster + skirting * (0.55f * (1.0f + 0.3f * c) - plaster);
  }
}

// Albedo × pattern at surface point (u_m, v_m), point-sampled (top and bottom faces).
template <Pattern P>
PARALLAX_RENDER_INLINE float pattern_albedo(const TextureBank& bank, const SurfaceStyle& s,
                                            double u_m, double v_m, int level) {
  const int iu = floor_int(u_m * s.inv_texel_m) + s.offset_u;
  const int iv = floor_int(v_m * s.inv_texel_m) + s.offset_v;
  const PatternSpan span = pattern_span<P>(static_cast<float>(u_m), footprint_of(s, level), 0.0f);
  return s.albedo * pattern_factor<P>(static_cast<float>(bank.sample(level, iu, iv)), span,
                                      static_cast<float>(v_m));
}

// Calls f(std::integral_constant<Pattern, p>{}), turning a run-time pattern into a
// compile-time one.
template <class F>
inline void with_pattern(Pattern p, F&& f) {
  switch (p) {
    case Pattern::kPlain:
      f(std::integral_constant<Pattern, Pattern::kPlain>{});
      break;
    case Pattern::kStripes:
      f(std::integral_constant<Pattern, Pattern::kStripes>{});
      break;
    case Pattern::kChecker:
      f(std::integral_constant<Pattern, Pattern::kChecker>{});
      break;
    case Pattern::kNoise:
      f(std::integral_constant<Pattern, Pattern::kNoise>{});
      break;
    case Pattern::kCloth:
      f(std::integral_constant<Pattern, Pattern::kCloth>{});
      break;
    case Pattern::kFloorTiles:  // floor_pattern.hpp, never a part's or wall's pattern
    case Pattern::kWallPlaster:
      f(std::integral_constant<Pattern, Pattern::kWallPlaster>{});
      break;
  }
}

inline float surface_albedo(const TextureBank& bank, const SurfaceStyle& s, double u_m, double v_m,
                            int level) {
  float a = 0.0f;
  with_pattern(s.pattern,
               [&](auto pc) { a = pattern_albedo<decltype(pc)::value>(bank, s, u_m, v_m, level); });
  return a;
}

}  // namespace parallax::sim
