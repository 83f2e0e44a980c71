// The two ray casters behind StereoRenderer (internal to sim_hal/render).
//
// cast_columns: the fast path, exact only for pitch 0. Then every image column's rays lie
// in one vertical plane, so each part's footprint is intersected once per column, the rows
// it covers form one interval, and a per-column depth buffer over those rows resolves
// visibility; floor and wall rows follow analytically.
// cast_pixels: the reference path for any pitch: one full ray per pixel against every part
// whose bearing range (bearing_cull.hpp) reaches the pixel's column in its row.
// Both use the same per-ray tests and shading, so at pitch 0 they agree (tested).
#pragma once

#include <cstdint>
#include <vector>

#include "sim_hal/render/bearing_cull.hpp"
#include "sim_hal/render/prepared_scene.hpp"
#include "sim_hal/render/render_target.hpp"
#include "sim_hal/render/sensor_noise.hpp"
#include "sim_hal/render/stereo_rig.hpp"
#include "sim_hal/render/texture_bank.hpp"

namespace parallax::sim {

// Ground-truth accumulators of one obstacle over one view.
struct SlotStats {
  int visible_px = 0;
  int unoccluded_px = 0;
  int x_min = 1 << 30;
  int y_min = 1 << 30;
  int x_max = -1;
  int y_max = -1;
  float nearest_depth_m = 0.0f;
  std::uint32_t stamp = 0xffffffffU;  // last pixel counted in unoccluded_px (pixel caster)
};

// Where one eye's results go; depth_m, instance and stats are null for a view rendered
// without ground truth.
struct EyeTarget {
  std::uint8_t* image = nullptr;
  float* depth_m = nullptr;
  std::uint16_t* instance = nullptr;
  SlotStats* stats = nullptr;
};

struct CastInputs {
  const StereoRig* rig = nullptr;
  const PreparedScene* scene = nullptr;
  const TextureBank* bank = nullptr;
  EyePose eye{};
  SensorNoise* noise = nullptr;  // null: noiseless
};

// Reused storage of the casters, sized on first use.
struct CasterScratch {
  struct PartColumn {
    double s_side = -1.0;  // footprint entry distance when its side wall is visible, else −1
    double u_m = 0.0;
    double cos_incidence = 1.0;
    float shade = 1.0f;
    int level = 0;
  };
  struct Interval {
    int slot = 0;
    int first = 0;
    int last = 0;
  };
  // Per row.
  std::vector<double> row_b;      // (v − cy)/fy
  std::vector<double> row_inv_b;  // its inverse
  std::vector<float> row_b_f;
  std::vector<float> row_inv_b_f;
  std::vector<float> zeros;      // stands in for the noise when there is none
  std::vector<int> floor_level;  // mip level of the floor seen in this row
  std::vector<double> zbuf;      // horizontal hit distance in the current column
  std::vector<int> owner;        // part index or one of the background codes
  // Per part.
  std::vector<PartColumn> parts;
  std::vector<BearingSpan> bearings;  // of its bounding circle, this eye
  std::vector<int> part_u0;           // columns [u0, u1] it can cover, this eye (and row)
  std::vector<int> part_u1;
  std::vector<Interval> intervals;
  // Column-major outputs (each column contiguous), transposed once at the end.
  std::vector<std::uint8_t> image_t;
  std::vector<float> depth_t;
  std::vector<std::uint16_t> instance_t;
  void size_for(const StereoRig& rig, std::size_t n_parts);
};

// Bearing spans of every part's bounding circle from this eye, into scratch.bearings.
void cull_parts(const PreparedScene& scene, const EyePose& eye, CasterScratch& scratch);

void cast_columns(const CastInputs& in, CasterScratch& scratch, EyeTarget out);
void cast_pixels(const CastInputs& in, CasterScratch& scratch, EyeTarget out);

}  // namespace parallax::sim
