// Per-pixel shading shared by both casters (internal to sim_hal/render): surface albedo ×
// pattern × light, the mip level for the pixel's footprint, the sky, and quantisation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sim_hal/render/floor_pattern.hpp"
#include "sim_hal/render/prepared_scene.hpp"
#include "sim_hal/render/ray_geometry.hpp"
#include "sim_hal/render/surface_pattern.hpp"
#include "sim_hal/render/texture_bank.hpp"
#include "sim_hal/render/vertical_pattern.hpp"

namespace parallax::sim {

// Owner codes for pixels that see no part.
inline constexpr int kOwnerSky = -1;
inline constexpr int kOwnerFloor = -2;
inline constexpr int kOwnerWall = -3;

// Squared pixel footprint on a vertical surface at depth Z seen at incidence cos_incidence
// (stretched sideways when oblique; the clamp stops grazing faces going to mip infinity).
inline double side_footprint_sq(double depth_m, double inv_f, double cos_incidence) {
  const double f = depth_m * inv_f;
  return f * f / std::max(cos_incidence, 0.25);
}

// Squared pixel footprint on a horizontal surface (floor, tops) at depth Z, for a ray whose
// depth-1 direction has vertical component `up`: at grazing angles the pixel is stretched
// along the ray by about 1 + 1/|up|. (At pitch 0, up is −(v − cy)/fy, one value per row,
// which lets the column caster compute the floor's mip level once per row.)
inline double flat_footprint_sq(double depth_m, double inv_f, double up) {
  const double f = depth_m * inv_f;
  return f * f * (1.0 + 1.0 / std::max(std::abs(up), 1e-3));
}

inline float sky_grey(const PreparedScene& sc, double up) {
  // A plain ceiling glow, brighter upwards: nothing to match there, as in life.
  return sc.light.level * (170.0f + 40.0f * static_cast<float>(std::clamp(up, 0.0, 1.0)));
}

inline float floor_grey(const PreparedScene& sc, const TextureBank& bank, double px, double py,
                        int level) {
  const auto x_t = static_cast<float>(px * sc.floor.inv_texel_m);
  const auto y_t = static_cast<float>(py * sc.floor.inv_texel_m);
  float albedo = 0.0f;
  floor_albedo(bank, sc.floor, FloorLevel::make(bank, level), &x_t, &y_t, 1, &albedo);
  return albedo * sc.floor_shade;
}

// One point of a vertical surface (the pixel caster's way; the column caster does rows in
// chunks), filtered over a pixel `width_m` wide on the surface.
template <Pattern P>
inline float vertical_point_albedo(const TextureBank& bank, const SurfaceStyle& st, double u_m,
                                   double z_m, int level, double width_m) {
  const VerticalColumn col = VerticalColumn::make<P>(bank, st, u_m, level, width_m);
  const auto z = static_cast<float>(z_m);
  float albedo = 0.0f;
  vertical_albedo<P>(col, &z, 1, &albedo);
  return albedo;
}

inline float wall_grey(const PreparedScene& sc, const TextureBank& bank, const WallHit& w,
                       double z_m, double depth_m, double inv_f) {
  const auto i = static_cast<std::size_t>(w.wall);
  const SurfaceStyle& st = sc.walls[i];
  const int level = mip_level(st, side_footprint_sq(depth_m, inv_f, w.cos_incidence));
  return vertical_point_albedo<Pattern::kWallPlaster>(
             bank, st, w.u_m, z_m, level, depth_m * inv_f / std::max(w.cos_incidence, 0.05)) *
         sc.wall_shade[i];
}

inline float cap_grey(const PreparedScene& sc, const TextureBank& bank, const PreparedPart& p,
                      double px, double py, bool top, double depth_m, double inv_f, double up) {
  double lx = 0.0;
  double ly = 0.0;
  part_local(p, px, py, lx, ly);
  const int level = mip_level(p.style, flat_footprint_sq(depth_m, inv_f, up));
  return surface_albedo(bank, p.style, lx, ly, level) * (top ? sc.top_shade : sc.bottom_shade);
}

// Rounds and saturates to the 8-bit sensor range.
// (Written as selects, which compile to branch-free min/max, unlike std::clamp here.)
[[gnu::always_inline]] inline std::uint8_t to_pixel(float grey) {
  float g = grey + 0.5f;
  g = g > 0.0f ? g : 0.0f;
  g = g < 255.0f ? g : 255.0f;
  return static_cast<std::uint8_t>(g);
}

}  // namespace parallax::sim
