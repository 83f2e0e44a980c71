// The floor's look: 0.5 m tiles of slightly different brightness with 1 cm grout lines,
// and speckle from the TextureBank, bilinearly filtered (the floor is seen at all angles,
// so no image axis lines up with its texels, and point-sampled texels would snap to pixel
// centres differently in each eye).
//
// The floor is about half of every image, so it is shaded a chunk of points at a time in
// loops the compiler vectorises; both casters call the same function, so they agree.
// Coordinates are in level-0 texels (5 mm) and must be ≥ 0 (inside the room).
#pragma once

#include <cstdint>

#include "sim_hal/render/surface_style.hpp"
#include "sim_hal/render/texture_bank.hpp"

namespace parallax::sim {

inline constexpr int kFloorChunk = 64;  // points per floor_albedo call, at most

// What the floor shader needs for one mip level.
struct FloorLevel {
  const std::uint8_t* texels = nullptr;
  int log2_side = TextureBank::kLog2Size;
  int mask = TextureBank::kSize - 1;
  float inv_scale = 1.0f;     // level-0 texels → texels of this level
  float grout_texels = 2.0f;  // grout width, never thinner than a pixel ...
  float grout_gain = 0.5f;    // ... and fainter where widened, so its average stays right

  static FloorLevel make(const TextureBank& bank, int level);
};

// Albedo of n ≤ kFloorChunk floor points (x_t[i], y_t[i]) in level-0 texels.
void floor_albedo(const TextureBank& bank, const SurfaceStyle& style, const FloorLevel& level,
                  const float* x_t, const float* y_t, int n, float* albedo);

}  // namespace parallax::sim
