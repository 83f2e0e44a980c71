#include "sim_hal/render/surface_style.hpp"

namespace parallax::sim {
namespace {

SurfaceStyle make(float albedo, Pattern pattern, float texel_m, std::uint64_t h) {
  SurfaceStyle s;
  s.albedo = albedo;
  s.pattern = pattern;
  s.texel_m = texel_m;
  s.inv_texel_m = 1.0f / texel_m;
  s.offset_u = static_cast<std::int32_t>(h & 0xfff);
  s.offset_v = static_cast<std::int32_t>((h >> 12) & 0xfff);
  s.cell_seed = static_cast<std::uint32_t>(h >> 32);
  return s;
}

Pattern pattern_of(Texture t) {
  switch (t) {
    case Texture::kPlain:
      return Pattern::kPlain;
    case Texture::kStripes:
      return Pattern::kStripes;
    case Texture::kChecker:
      return Pattern::kChecker;
    case Texture::kNoise:
      return Pattern::kNoise;
    case Texture::kCloth:
      return Pattern::kCloth;
  }
  return Pattern::kNoise;
}

float texel_of(Texture t) {
  switch (t) {
    case Texture::kPlain:
      return 0.02f;
    case Texture::kCloth:
      return 0.004f;
    default:
      return 0.008f;
  }
}

}  // namespace

SurfaceStyle part_style(const Part& p, std::uint64_t world_seed, int obstacle_id, int part_index) {
  const std::uint64_t h = mix64(world_seed ^ mix64((static_cast<std::uint64_t>(obstacle_id) << 20) ^
                                                   static_cast<std::uint64_t>(part_index)));
  return make(grey_of(p.colour), pattern_of(p.texture), texel_of(p.texture), h);
}

SurfaceStyle floor_style(std::uint64_t world_seed) {
  const std::uint64_t h = mix64(world_seed ^ 0xf100f100ULL);
  // Mid-grey floor whose brightness varies a little from world to world.
  const float albedo = 120.0f + 40.0f * unit_float(static_cast<std::uint32_t>(h >> 8));
  return make(albedo, Pattern::kFloorTiles, 0.005f, h);  // floor_albedo assumes 5 mm
}

SurfaceStyle wall_style(std::uint64_t world_seed, int wall_index) {
  const std::uint64_t h = mix64(world_seed ^ (0x3a11ULL + static_cast<std::uint64_t>(wall_index)));
  const float albedo = 165.0f + 35.0f * unit_float(static_cast<std::uint32_t>(h >> 8));
  return make(albedo, Pattern::kWallPlaster, 0.01f, h);
}

}  // namespace parallax::sim
