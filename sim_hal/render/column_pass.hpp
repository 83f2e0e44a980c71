// The column caster's two passes over one image column (internal to sim_hal/render; see
// caster.hpp): visibility (which surface each row sees, at what distance) and shading.
#pragma once

#include <cstdint>

#include "sim_hal/render/caster.hpp"
#include "sim_hal/render/ray_geometry.hpp"

namespace parallax::sim {

// One column's horizontal ray and where its pixels go.
struct ColumnRay {
  int u = 0;
  double ox = 0.0;  // eye
  double oy = 0.0;
  double h = 0.0;
  double dx = 0.0;  // unit horizontal direction
  double dy = 0.0;
  double n = 1.0;  // |horizontal part| of the column's depth-1 rays: depth = s/n
  double inv_n = 1.0;
  double inv_f = 1.0;
  WallHit wall{};
  const float* noise = nullptr;  // this column's noise per row (zeros when noiseless)
  std::uint8_t* img = nullptr;   // this column of the column-major image
};

// Fills scratch.zbuf / owner / parts for the column; adds each obstacle's unoccluded rows
// to stats (null: no ground truth).
void resolve_column(const ColumnRay& ray, const StereoRig& rig, const PreparedScene& scene,
                    CasterScratch& scratch, SlotStats* stats);

// Shades the column from scratch into ray.img; counts visible pixels and boxes into stats.
void shade_column(const ColumnRay& ray, const PreparedScene& scene, const TextureBank& bank,
                  const CasterScratch& scratch, SlotStats* stats);

}  // namespace parallax::sim
