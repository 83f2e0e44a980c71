#include "sim_hal/render/floor_pattern.hpp"

#include <algorithm>

namespace parallax::sim {

FloorLevel FloorLevel::make(const TextureBank& bank, int level) {
  FloorLevel f;
  f.texels = bank.level_data(level);
  f.log2_side = TextureBank::kLog2Size - level;
  f.mask = (1 << f.log2_side) - 1;
  f.inv_scale = 1.0f / static_cast<float>(1 << level);
  f.grout_texels = static_cast<float>(std::max(2, 1 << level));
  f.grout_gain = 1.0f - 1.0f / f.grout_texels;
  return f;
}

void floor_albedo(const TextureBank& bank, const SurfaceStyle& style, const FloorLevel& fl,
                  const float* __restrict x_t, const float* __restrict y_t, int n,
                  float* __restrict albedo) {
  // Three passes so that the arithmetic ones vectorise; only the lookups stay scalar.
  constexpr float kTileTexels = 100.0f;
  alignas(16) int i00[kFloorChunk];
  alignas(16) int i01[kFloorChunk];
  alignas(16) int i10[kFloorChunk];
  alignas(16) int i11[kFloorChunk];
  alignas(16) int tile[kFloorChunk];
  alignas(16) float fx[kFloorChunk];
  alignas(16) float fy[kFloorChunk];
  alignas(16) float grout[kFloorChunk];
  const float off_u = static_cast<float>(style.offset_u);
  const float off_v = static_cast<float>(style.offset_v);
  const int cell = static_cast<int>(style.cell_seed & 31U);
  const int mask = fl.mask;
  const int shift = fl.log2_side;
  for (int i = 0; i < n; ++i) {
    // Tile and grout: position within the tile, in texels.
    const float tx = x_t[i] * (1.0f / kTileTexels);
    const float ty = y_t[i] * (1.0f / kTileTexels);
    const int ti = static_cast<int>(tx);
    const int tj = static_cast<int>(ty);
    const float gx = (tx - static_cast<float>(ti)) * kTileTexels;
    const float gy = (ty - static_cast<float>(tj)) * kTileTexels;
    // Bitwise or: a short-circuit || would be a branch and stop vectorisation.
    grout[i] = static_cast<float>(static_cast<int>(gx < fl.grout_texels) |
                                  static_cast<int>(gy < fl.grout_texels));
    tile[i] = ((tj & 31) << 5) | ((ti + cell) & 31);
    // Bilinear taps: texel centres sit at integer coordinates of the level.
    const float xl = (x_t[i] + off_u) * fl.inv_scale - 0.5f;
    const float yl = (y_t[i] + off_v) * fl.inv_scale - 0.5f;
    const int x0 = static_cast<int>(xl);
    const int y0 = static_cast<int>(yl);
    fx[i] = xl - static_cast<float>(x0);
    fy[i] = yl - static_cast<float>(y0);
    const int r0 = (y0 & mask) << shift;
    const int r1 = ((y0 + 1) & mask) << shift;
    const int c0 = x0 & mask;
    const int c1 = (x0 + 1) & mask;
    i00[i] = r0 | c0;
    i01[i] = r0 | c1;
    i10[i] = r1 | c0;
    i11[i] = r1 | c1;
  }
  alignas(16) float t00[kFloorChunk];
  alignas(16) float t01[kFloorChunk];
  alignas(16) float t10[kFloorChunk];
  alignas(16) float t11[kFloorChunk];
  alignas(16) float gain[kFloorChunk];
  const std::uint8_t* texels = fl.texels;
  for (int i = 0; i < n; ++i) {
    t00[i] = texels[i00[i]];
    t01[i] = texels[i01[i]];
    t10[i] = texels[i10[i]];
    t11[i] = texels[i11[i]];
    gain[i] = bank.tile_gain_at(tile[i]);
  }
  const float a = style.albedo;
  const float grout_albedo = a * fl.grout_gain;
  for (int i = 0; i < n; ++i) {
    const float top = t00[i] + fx[i] * (t01[i] - t00[i]);
    const float bottom = t10[i] + fx[i] * (t11[i] - t10[i]);
    const float c = (top + fy[i] * (bottom - top) - 128.0f) * (1.0f / 128.0f);
    const float tiled = a * gain[i] * (1.0f + 0.5f * c);
    const float grouted = grout_albedo * (1.0f + 0.2f * c);
    albedo[i] = tiled + grout[i] * (grouted - tiled);
  }
}

}  // namespace parallax::sim
